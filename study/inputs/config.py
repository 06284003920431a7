"""The study configuration: read once, validated once, passed down as one frozen object.

``data/study.toml`` (or any file given with ``--config``) has these sections. A file needs only
what it changes: it is merged, table by table and key by key, over the study.toml installed with
the package (:func:`packaged_defaults`), whose model sections hold the paper's values; an unknown
section or key is refused, so a typo never falls back to a default.

- ``[mechanism]`` the operating point and the assembly mode (paper section 3.1):
  ``forward_speed_m_s`` (0.3), ``crank_speed_r_min`` (60), ``duckbill_length_mm`` (l10, 300),
  ``sigma_E`` (-1: E on the right of D->F), ``sigma_H`` (+1: H on the left of G->C);
- ``[goals]`` the goal functions f1..f5 (section 3.2): ``height_mm`` (300), ``lower_band_mm``
  (200), ``lower_width_mm`` (20), ``upper_band_mm`` (25), ``upper_width_mm`` (200),
  ``theta10_min_deg`` (285), ``theta10_max_deg`` (315), ``bands`` ("continuous", or "sampled":
  the paper's band ends j1, j2, k1, k2 as sample indices), ``min_transmission_deg`` (absent: no g5);
- ``[stages]`` the stage windows of the swing-angle metrics (section 4), as offsets from an anchor:
  ``anchor`` ("lowest": each design's own lowest point a; or a crank angle in degrees, 111 for
  paper-x's fixed windows), ``planting_deg`` ([-12, 6] around the anchor),
  ``receiving_point_deg`` (-102: the best receiving point c), ``receiving_deg`` ([-9, 9] around c);
- ``[acceptance]`` the practical limits a design must pass to be ``accepted`` (issue 11); the
  height limit follows the height goal, ``height_max_factor`` (1.5) x ``[goals] height_mm``, unless
  the file states it in mm, ``height_max_mm`` (the absolute limit wins; a file gives one of the two);
- ``[bounds]`` the search interval of each design variable, ``l1_mm = [150.0, 250.0]`` ...
  ``gamma_deg = [0.0, 360.0]`` ([lower, upper], mm and deg; a variable left out keeps the paper's
  bounds of section 3.4, :func:`study.inputs.designs.bounds_deg`, data/designs.toml lb and ub);
- ``[problem]`` ``samples`` (crank samples per revolution) and ``compress`` (what the algorithms
  see); ``[campaign]``, ``[hybrid]``, ``[nsga2]``, ``[nsga3]``, ``[history]``, ``[baseline]`` the
  search (see ``study.search.hybrid``); ``[robustness]`` the tolerance check of the recommendation;
  ``[compare]`` the algorithm comparison (``study.experiments.compare``).

Defaults are defined once: those of the model sections are the fields of the default model
objects (``Mechanism()``, ``Goals()``, ``Stages()``, ``Acceptance()``), read in the file's units
into :data:`MODEL_DEFAULTS`; [robustness]'s are :data:`ROBUSTNESS_DEFAULTS`. The packaged
study.toml states the same values (a test checks it) and every other key's.

Validation happens in one place (:mod:`study.inputs.validation`): one
:class:`~study.errors.InputError` naming the file, the section, the key and the bad value. The
model objects (:class:`~study.model.kinematics.Mechanism`, :class:`~study.model.metrics.Goals`,
...) are built from the file (:mod:`study.inputs.loading`); no other module keeps a default the
file cannot change. :func:`study.results.identity.run_hash` is what makes results comparable: the
settings that change a run's result, the model and search code, the bounds and the design the
reference points use; not the list of seeds or algorithms, so adding a seed runs only the new one.

This module re-exports the configuration's public names from the modules it was split into (issue
29): :mod:`study.inputs.schema` (sections, keys, units, defaults), :mod:`study.inputs.loading`
(TOML reading, :func:`load_config`, :class:`Config`) and :mod:`study.inputs.validation` (the
checks, one message format); the hashes of the results' identity are
:mod:`study.results.identity`'s (the results layer, above the inputs).
"""

from study.inputs.loading import *  # noqa: F403
from study.inputs.loading import __all__ as _loading
from study.inputs.schema import *  # noqa: F403
from study.inputs.schema import __all__ as _schema
from study.inputs.validation import *  # noqa: F403
from study.inputs.validation import __all__ as _validation

__all__ = [*_schema, *_loading, *_validation]
