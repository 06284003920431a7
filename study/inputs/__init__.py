"""The inputs: named designs and bounds (``designs``, read from ``data/``), the study configuration,
its schema, defaults and validation (``config``). Below the search and the results; beside the
figures.
"""
