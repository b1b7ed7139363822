"""Pure-Python side of the soil-stiffness study: contact laws, analytic references,
case validation, exponent fitting, comparison tables and figures.

Nothing here imports YADE; everything is testable with numpy/scipy/pandas alone.
"""
