from ._cache import cache_files as cache_files
from ._cache import cache_folder as cache_folder
from ._cache import clear_cache as clear_cache
from ._config import BACKENDS as BACKENDS
from ._config import Config as Config
from ._config import available as available
from ._config import config as config
from ._config import one_blas_thread as one_blas_thread
from ._launch import (
    prepare as prepare,
)

__all__ = [
    "BACKENDS",
    "Config",
    "available",
    "cache_files",
    "cache_folder",
    "clear_cache",
    "config",
    "one_blas_thread",
    "prepare",
]
