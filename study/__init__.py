"""study: multi-objective design of the double five-bar planting mechanism of a rapeseed
pot-seedling transplanter (Liao et al. 2015, Trans. CSAM 46(11):49-56)."""

__version__ = "0.1.0"
