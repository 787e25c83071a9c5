# The Python module interaction_landscapes (pybind11): filled in by the Python work.
