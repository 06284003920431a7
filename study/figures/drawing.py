"""The mechanism drawn to scale for the workshop: a DXF file (ezdxf) and the same drawing as SVG.

It draws what is already computed: a :class:`Skeleton` holds the frame pivots, the joints at
the named poses and the path of P, all in the machine's frame (origin A, x forward of the
machine's travel, y up), in mm, straight from ``study.model.kinematics.solve``. Nothing is
solved here.

DXF layers (units mm, ``$INSUNITS`` = 4)::

    FRAME               the pivots A, B, C (POINT and a circle each) and the frame plate ABC
    LINKS_POSE_A        centre lines of the moving links at the lowest point a (pose A)
    JOINTS_POSE_A       the joints D, E, F, G, H at pose A (POINT and a circle each), and P's POINT
    LINKS_POSE_C        the same at the receiving point c (pose C)
    JOINTS_POSE_C
    PATH                the path of P relative to the frame, one closed polyline
    SOIL                the soil surface for the shallowest and the deepest planting depth
    DIMENSIONS          every link length l1..l10 (aligned DIMENSIONs at pose A), the frame
                        angles theta1, theta2 and the link angles alpha, beta (angular DIMENSIONs),
                        gamma and a table of the 14 parameters (TEXT)
    ADJUSTMENT          per plant spacing the design serves, the pivots B and C of its setting
                        (POINT and a circle each) and a label with the spacing and the setting

A pose is a layer suffix (not a block), so that a CAD user switches a pose on and off with its
layers and every entity sits at its true coordinates, with no block transformation to undo.
The SVG is the DXF rendered by ezdxf's own drawing add-on (:func:`svg_text`), at 1:1 in mm:
the same entities, the same layers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import ezdxf
import numpy as np
from ezdxf.addons.drawing import Frontend, RenderContext, layout, svg
from ezdxf.addons.drawing.config import BackgroundPolicy, ColorPolicy, Configuration, LineweightPolicy

from study.model.kinematics import Kinematics

#: the links of a pose: the moving links' centre lines, by their end points (as plots.LINKS)
POSE_LINKS = ("AD", "BF", "DE", "DG", "EF", "GH", "CH", "GP")
#: the moving joints of a pose (P, the duckbill's tip, is drawn as a point only)
JOINTS = "DEFGH"
PIVOTS = "ABC"
#: radius of the joint and pivot circles [mm]
JOINT_RADIUS, PIVOT_RADIUS = 4.0, 6.0
#: layer -> (ACI colour, linetype, lineweight [1/100 mm])
LAYERS = {
    "FRAME": (7, "Continuous", 50),
    "LINKS_POSE_A": (7, "Continuous", 50),
    "JOINTS_POSE_A": (7, "Continuous", 35),
    "LINKS_POSE_C": (8, "DASHED", 25),
    "JOINTS_POSE_C": (8, "Continuous", 25),
    "PATH": (1, "Continuous", 35),
    "SOIL": (30, "DASHED", 25),
    "DIMENSIONS": (5, "Continuous", 18),
    "ADJUSTMENT": (3, "Continuous", 18),
}
#: link symbol -> its end points (l10 is the duckbill GP)
LENGTHS = {"l1": "AB", "l2": "AC", "l3": "AD", "l4": "DE", "l5": "EF", "l6": "BF", "l7": "DG",
           "l8": "CH", "l9": "GH", "l10": "GP"}  # fmt: skip
TEXT_HEIGHT = 7.0  # [mm] at 1:1


@dataclass(frozen=True)
class Skeleton:
    """The computed geometry a drawing shows. Points are complex, x + i y, in mm.

    Attributes
    ----------
    frame : dict
        The pivots ``A``, ``B``, ``C``. [mm]
    poses : dict
        Pose name (``"POSE_A"``, ``"POSE_C"``) -> joint name (``D`` .. ``H``, ``P``) -> point. [mm]
    cranks_deg : dict
        Pose name -> its crank angle theta3. [deg]
    path : array (M,)
        P relative to the frame over one revolution. [mm]
    soil : dict
        Label -> height y of the soil surface in the frame (a planting depth). [mm]
    parameters : list of (str, str)
        The table of the 14 parameters as made: (symbol, value with unit), drawn as text.
    title : str
        One line naming the design.
    adjustments : dict
        Label (a plant spacing and its setting) -> pivot name (``B``, ``C``) -> point: the pivots
        of each setting the design serves. [mm]
    """

    frame: dict[str, complex]
    poses: dict[str, dict[str, complex]]
    cranks_deg: dict[str, float]
    path: np.ndarray
    soil: dict[str, float]
    parameters: list[tuple[str, str]]
    title: str
    adjustments: dict[str, dict[str, complex]] = field(default_factory=dict)

    @classmethod
    def from_kinematics(
        cls,
        poses: Kinematics,
        names: tuple[str, ...],
        path: Kinematics,
        soil: dict[str, float],
        parameters: list[tuple[str, str]],
        title: str,
        adjustments: dict[str, dict[str, complex]] | None = None,
    ) -> Skeleton:
        """From one design's kinematics at the poses (shape (1, K), one crank angle per name)
        and over one revolution (shape (1, M)); ``adjustments`` as the attribute."""
        frame = {"A": 0j, "B": complex(poses.B[0, 0]), "C": complex(poses.C[0, 0])}
        out = {
            name: {j: complex(getattr(poses, j)[0, k]) for j in JOINTS + "P"} for k, name in enumerate(names)
        }
        cranks = {name: float(np.degrees(poses.theta3[0, k])) % 360.0 for k, name in enumerate(names)}
        return cls(frame, out, cranks, np.asarray(path.P[0]), dict(soil), list(parameters), title,
                   dict(adjustments or {}))  # fmt: skip

    def point(self, pose: str, name: str) -> complex:
        """A pivot (``A``, ``B``, ``C``) or a joint of a pose. [mm]"""
        return self.frame[name] if name in self.frame else self.poses[pose][name]


def _xy(z: complex) -> tuple[float, float]:
    return (float(z.real), float(z.imag))


def _angle_deg(z: complex) -> float:
    return math.degrees(math.atan2(z.imag, z.real)) % 360.0


#: the drawing's dimension style: 1 drawing unit = 1 mm measured (ezdxf's own EZDXF style
#: measures metres in cm), one decimal kept (the 0.5 steps), colours by layer
DIMSTYLE = "WORKSHOP"


def _dimstyle(doc) -> None:
    style = doc.dimstyles.duplicate_entry("EZDXF", DIMSTYLE)
    for key, value in {
        "dimlfac": 1.0, "dimdec": 1, "dimadec": 1, "dimzin": 0, "dimazin": 0, "dimtxt": 0.6 * TEXT_HEIGHT,
        "dimasz": 3.5, "dimexe": 2.0, "dimexo": 2.0, "dimgap": 1.0, "dimtad": 1,
        **dict.fromkeys(("dimclrd", "dimclre", "dimclrt"), LAYERS["DIMENSIONS"][0]),
    }.items():  # fmt: skip
        style.dxf.set(key, value)


def mechanism_dxf(sk: Skeleton) -> ezdxf.document.Drawing:
    """The drawing as a DXF document (R2010, units mm). Save it with ``doc.saveas(path)``."""
    doc = ezdxf.new("R2010", setup=True, units=ezdxf.units.MM)
    doc.header["$MEASUREMENT"] = 1  # metric
    for name, (color, linetype, lineweight) in LAYERS.items():
        doc.layers.add(name, color=color, linetype=linetype, lineweight=lineweight)
    _dimstyle(doc)
    msp = doc.modelspace()
    size = max(np.ptp(sk.path.real), np.ptp(sk.path.imag), 1.0)
    ltscale = {"ltscale": 0.2 * size / 10.0}

    def text(s: str, at: complex, layer: str, height: float = TEXT_HEIGHT, align: str = "LEFT"):
        t = msp.add_text(s, height=height, dxfattribs={"layer": layer, "style": "OpenSans"})
        t.set_placement(_xy(at), align=ezdxf.enums.TextEntityAlignment[align])

    # the frame
    for name in PIVOTS:
        z = sk.frame[name]
        msp.add_point(_xy(z), dxfattribs={"layer": "FRAME"})
        msp.add_circle(_xy(z), PIVOT_RADIUS, dxfattribs={"layer": "FRAME"})
        text(name, z + complex(-3.0, 1.0) * PIVOT_RADIUS, "FRAME")
    for p, q in ("AB", "BC", "CA"):
        msp.add_line(_xy(sk.frame[p]), _xy(sk.frame[q]), dxfattribs={"layer": "FRAME"})
    # the poses
    for pose in sk.poses:
        links, joints = f"LINKS_{pose}", f"JOINTS_{pose}"
        for p, q in POSE_LINKS:
            attribs = {"layer": links, **(ltscale if pose != "POSE_A" else {})}
            msp.add_line(_xy(sk.point(pose, p)), _xy(sk.point(pose, q)), dxfattribs=attribs)
        for name in JOINTS:
            z = sk.poses[pose][name]
            msp.add_point(_xy(z), dxfattribs={"layer": joints})
            msp.add_circle(_xy(z), JOINT_RADIUS, dxfattribs={"layer": joints})
            text(
                f"{name}{'' if pose == 'POSE_A' else '′'}", z + 1.5 * JOINT_RADIUS, joints, 0.8 * TEXT_HEIGHT
            )
        msp.add_point(_xy(sk.poses[pose]["P"]), dxfattribs={"layer": joints})
        label = "a" if pose == "POSE_A" else "c" if pose == "POSE_C" else pose
        words = f"P ({label}, θ3 = {sk.cranks_deg[pose]:.1f}°)"
        if pose == "POSE_A":
            text(words, sk.poses[pose]["P"] + complex(8, -4), joints)
        else:  # the receiving point lies inside the path: labelled to its left
            text(words, sk.poses[pose]["P"] + complex(-8, -4), joints, align="RIGHT")
    # the path and the soil
    msp.add_lwpolyline([_xy(z) for z in sk.path], close=True, dxfattribs={"layer": "PATH"})
    x0, x1 = float(sk.path.real.min()) - 40.0, float(sk.path.real.max()) + 40.0
    for label, y in sk.soil.items():
        msp.add_line((x0, y), (x1, y), dxfattribs={"layer": "SOIL", **ltscale})
        text(label, complex(x1 + 5.0, y - 0.5 * TEXT_HEIGHT), "SOIL", 0.8 * TEXT_HEIGHT)
    _dimensions(msp, sk, text)
    # the pivots of each setting the design serves
    for k, (label, pivots) in enumerate(sk.adjustments.items()):
        for z in pivots.values():
            msp.add_point(_xy(z), dxfattribs={"layer": "ADJUSTMENT"})
            msp.add_circle(_xy(z), 0.5 * PIVOT_RADIUS, dxfattribs={"layer": "ADJUSTMENT"})
        anchor = sk.frame["B"] + complex(2.0 * PIVOT_RADIUS, -(k + 2) * 1.2 * TEXT_HEIGHT)
        text(label, anchor, "ADJUSTMENT", 0.7 * TEXT_HEIGHT)
    return doc


def _dimensions(msp, sk: Skeleton, text) -> None:
    """Aligned dimensions of l1..l10 and angular dimensions of theta1, theta2, alpha, beta at
    pose A; gamma and the parameter table as text."""
    pose = "POSE_A"
    attribs = {"layer": "DIMENSIONS"}
    for k, (symbol, (p, q)) in enumerate(LENGTHS.items()):
        a, b = sk.point(pose, p), sk.point(pose, q)
        distance = (18.0 + 10.0 * (k % 3)) * (1 if k % 2 == 0 else -1)
        dim = msp.add_aligned_dim(p1=_xy(a), p2=_xy(b), distance=distance, dimstyle=DIMSTYLE,
                                  override={"dimpost": f"{symbol} = <>"}, dxfattribs=attribs)  # fmt: skip
        dim.render()
    A, B, C = sk.frame["A"], sk.frame["B"], sk.frame["C"]
    D, E, G, H, P = (sk.poses[pose][j] for j in "DEGHP")
    angles = [
        ("θ1", A, 0.0, _angle_deg(B - A), 0.35 * abs(B - A), False),
        ("θ2", A, 0.0, _angle_deg(C - A), 0.8 * abs(C - A), False),
        ("α", D, _angle_deg(E - D), _angle_deg(G - D), 0.75 * abs(G - D), True),
        ("β", G, _angle_deg(H - G), _angle_deg(P - G), 0.6 * abs(P - G), True),
    ]
    for symbol, centre, start, end, radius, signed in angles:
        if signed and (end - start) % 360.0 > 180.0:
            start, end = end, start  # a link angle measured clockwise (alpha or beta < 0)
            symbol = f"-{symbol}"
        dim = msp.add_angular_dim_cra(center=_xy(centre), radius=radius, start_angle=start, end_angle=end,
                                      distance=0.0, dimstyle=DIMSTYLE,
                                      override={"dimpost": f"{symbol} = <>"}, dxfattribs=attribs)  # fmt: skip
        dim.render()
    msp.add_line(_xy(A), _xy(A + 0.9 * abs(B - A)), dxfattribs=attribs)  # the +x reference of θ1, θ2
    # the parameter table and the title, to the right of the drawing
    every = np.concatenate([sk.path, [sk.point(p, q) for p in sk.poses for q in JOINTS + "P"], [A, B, C]])
    x = float(every.real.max()) + 60.0
    y = float(every.imag.max())
    text(sk.title, complex(x, y), "DIMENSIONS", 1.2 * TEXT_HEIGHT)
    y -= 2.2 * TEXT_HEIGHT
    for symbol, value in sk.parameters:
        text(f"{symbol} = {value}", complex(x, y), "DIMENSIONS")
        y -= 1.6 * TEXT_HEIGHT
    y -= 0.8 * TEXT_HEIGHT
    poses = ", ".join(f"{p.replace('_', ' ').lower()} at θ3 = {c:.1f}°" for p, c in sk.cranks_deg.items())
    for line in ("units mm, degrees; origin A, the machine travels towards -x, y up",
                 "pose a (solid): the lowest point a of P; pose c (dashed): the receiving point c",
                 poses):  # fmt: skip
        text(line, complex(x, y), "DIMENSIONS", 0.7 * TEXT_HEIGHT)
        y -= 1.2 * TEXT_HEIGHT


def svg_text(doc: ezdxf.document.Drawing, margin_mm: float = 40.0) -> str:
    """The DXF document's model space rendered as SVG by ezdxf's drawing add-on: black lines on
    white, the page fitted to the drawing at 1:1 (one drawing unit one mm on the page)."""
    msp = doc.modelspace()
    backend = svg.SVGBackend()
    cfg = Configuration(
        background_policy=BackgroundPolicy.WHITE,
        color_policy=ColorPolicy.COLOR,
        lineweight_policy=LineweightPolicy.ABSOLUTE,
    )
    Frontend(RenderContext(doc), backend, config=cfg).draw_layout(msp)
    page = layout.Page(0, 0, layout.Units.mm, margins=layout.Margins.all(margin_mm))
    return backend.get_string(page, settings=layout.Settings(scale=1.0, fit_page=False))
