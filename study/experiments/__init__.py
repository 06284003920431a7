"""The experiments: the one Dask task loop (``tasks``), the campaign (``make pareto``), the
algorithm comparison, the open questions, the sensitivity study and the benchmark.
"""
