"""Point clouds and PCD files through PCL.

``save_pcd(path, points, binary=True)`` writes (N, 3) or organized (H, W, 3) clouds
[m] (NaN marks a missing return) that pcl_viewer and every PCL tool read;
``load_pcd(path)`` reads them back with their layout.
"""

from ._core.perception import load_pcd, save_pcd

__all__ = ["load_pcd", "save_pcd"]
