"""The vehicle outside Python: a standalone C package and an FMI 3.0 FMU (spec exports.md).

Both are built from the model's own symbolic functions through the same
generation step as the compile cache (``symbolic.codegen.generate``).
"""

from __future__ import annotations

from .c_package import CPackage, write_c_package
from .provenance import ExportInfo, ExportUnsupported, data_marks

__all__ = ["CPackage", "ExportInfo", "ExportUnsupported", "data_marks", "write_c_package"]
