"""The results: the one layout of the results folder (``layout``), atomic Parquet writing and
reading with the study metadata (``store``), the stored rows (``rows``), global fronts
(``fronts``) and the decision rules (``decide``).
"""
