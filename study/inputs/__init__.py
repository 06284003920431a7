"""The inputs: named designs and bounds (``designs``, read from ``data/``), the study configuration:
its keys, units and defaults (``schema``), reading it (``loading``), checking it (``validation``),
all three in one import (``config``), and the ``[sheet]`` settings (``sheet_settings``). Below the
search and the results; beside the figures.
"""
