"""The figures: matplotlib (``plots``) and Plotly (``web``) drawings of data already computed (an
evaluation, a frame read from Parquet). They never evaluate or read files; only the documents and
the application import them.
"""
