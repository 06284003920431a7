"""The study configuration: read once, validated once, passed down as one frozen object.

``data/study.toml``, or any file given with ``--config``. A file needs only
what it changes: it is merged, table by table and key by key, over the study.toml installed with
the package (:func:`packaged_defaults`), whose model sections hold the paper's values; an unknown
section or key is refused, so a typo never falls back to a default.

Its sections: ``[mechanism]`` the operating point and the assembly mode (paper section 3.1),
``[goals]`` the goal functions f1..f5 (3.2), ``[stages]`` the stage windows of the swing-angle
metrics (4), ``[acceptance]`` the practical limits of ``accepted``, ``[dynamics]`` the mass model,
``[bounds]`` the search interval of each design variable (3.4), ``[problem]``, ``[campaign]``,
``[hybrid]``, ``[nsga2]``, ``[nsga3]``, ``[history]``, ``[baseline]`` the search
(``study.search.hybrid``), ``[robustness]``, ``[spacing]``, ``[sheet]`` and ``[compare]``. Every
key, its unit, default and rule is declared once in :mod:`study.inputs.schema` (a model section's
on the model field it sets) and listed, with its comment, in ``data/study.toml`` and
``docs/configuration.md`` (both tested against the schema).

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
