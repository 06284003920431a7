"""The search: the optimisation problem and its archive (``problem``), "no worse than paper-x"
(``pareto``), one hybrid DE + NSGA-II/III run (``hybrid``), its DE phases and operators
(``phases``, ``de``), pymoo's operators and survivals made the same on every machine
(``operators``), re-tuning and the multi-spacing problem (``retune``), the interval of
spacings one mechanism serves (``reach``), the paper's goal attainment (``baseline``) and the
run indicators (``indicators``).
"""
