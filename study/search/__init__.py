"""The search: the optimisation problem and its archive (``problem``), "no worse than paper-x"
(``pareto``), one hybrid DE + NSGA-II/III run (``hybrid``), the paper's goal attainment
(``baseline``) and the run indicators (``indicators``).
"""
