"""The application: the command line (``cli``) and the design explorer (``explorer``), thin shells
over the layers below.
"""
