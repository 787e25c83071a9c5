"""Interaction landscapes (Pirk et al., ACM TOG 2017) from Python.

Run scenes and custom drivers through the C++ pipeline, read and compare signatures, and
analyse dataset folders; results come back as numpy arrays. See docs/python.md.

    import interaction_landscapes as il
    sig = il.run_scene("sweep_chair", seed=3)
    sig.histograms.shape            # (attribute, span, bin)
    il.distance(sig, il.Signature.load("other.sig"))
"""

import os as _os


def _use_installed_scene_library():
    # An installed package finds the scene library installed with it, wherever the prefix
    # went: the install writes _installed.py with the library's path relative to this
    # folder. The build tree has no such file and keeps the compiled-in source path. An
    # IL_SCENE_LIBRARY already set wins.
    try:
        from . import _installed
    except ImportError:
        return
    here = _os.path.dirname(_os.path.abspath(__file__))
    library = _os.path.normpath(_os.path.join(here, _installed.SCENE_LIBRARY))
    if _os.path.isdir(library):
        _os.environ.setdefault("IL_SCENE_LIBRARY", library)


_use_installed_scene_library()

from ._core import (  # noqa: E402  (after the environment is set)
    ATTRIBUTES,
    DEFAULT_WEIGHTS,
    ConfigError,
    DataError,
    Dataset,
    DriverContext,
    DriverRegistry,
    Embedding,
    Error,
    IncompatibleError,
    IoError,
    Prediction,
    Retrieval,
    RuntimeFailure,
    Signature,
    __version__,
    classical_mds,
    distance,
    distance_detail,
    driver_seed,
    evaluate_retrieval,
    resolve_scene,
    run_pipeline,
    run_scene,
    scene_library_dir,
)


def open_dataset(path):
    """The dataset folder at `path` (the same as Dataset(path))."""
    return Dataset(path)


__all__ = [
    "ATTRIBUTES",
    "DEFAULT_WEIGHTS",
    "ConfigError",
    "DataError",
    "Dataset",
    "DriverContext",
    "DriverRegistry",
    "Embedding",
    "Error",
    "IncompatibleError",
    "IoError",
    "Prediction",
    "Retrieval",
    "RuntimeFailure",
    "Signature",
    "classical_mds",
    "distance",
    "distance_detail",
    "driver_seed",
    "evaluate_retrieval",
    "open_dataset",
    "resolve_scene",
    "run_pipeline",
    "run_scene",
    "scene_library_dir",
]
