"""Installed as sitecustomize.py by `make sanitize-python`: takes the editable install's
import hook out of sys.meta_path, so that `import pretouch` finds the copy beside the
sanitized module (build/sanitize/py) instead of build/dev, and says which one it found."""

import os
import sys

sys.meta_path[:] = [f for f in sys.meta_path if "ScikitBuild" not in type(f).__name__]
_expect = os.environ.get("PRETOUCH_EXPECT_CORE")
if _expect:
    import pretouch._core

    _where = os.path.realpath(pretouch._core.__file__)
    if not _where.startswith(os.path.realpath(_expect)):
        raise SystemExit(f"sanitize: pretouch._core came from {_where}, not from {_expect}")
