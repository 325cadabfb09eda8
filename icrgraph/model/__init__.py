"""The mechanism: links, joints and their kinds, the YAML file format, and the bundled library.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi`` beside this file,
which is also what a type checker reads).
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
