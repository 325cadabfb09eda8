from ._compiled import BACKENDS as BACKENDS
from ._compiled import Config as Config
from ._compiled import available as available
from ._compiled import cache_files as cache_files
from ._compiled import cache_folder as cache_folder
from ._compiled import clear_cache as clear_cache
from ._compiled import config as config
from ._compiled import one_blas_thread as one_blas_thread
from ._compiled import prepare as prepare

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
