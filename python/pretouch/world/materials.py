"""Material presets for scene files: :mod:`pretouch.materials`, re-exported where the world
package has always offered them."""

from ..materials import PRESETS, Material, material, material_from_table

__all__ = ["PRESETS", "Material", "material", "material_from_table"]
