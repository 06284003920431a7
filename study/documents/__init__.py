"""The documents: the reproduction table and the report with its sections, written from the
result files (every number in them read from a file, none typed).
"""
