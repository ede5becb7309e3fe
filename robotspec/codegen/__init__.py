"""The code generator users call: the model as NumPy, C and Python functions with operation counts."""
