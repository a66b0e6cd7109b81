"""Segment one cloud: ``python -m pretouch.perception CLOUD --output DIR``.

CLOUD is a PCD file (the sensor origin from its VIEWPOINT), or ``kinect`` for the real
Kinect frame shipped with the package. Writes ``segmentation.png`` (table, objects,
shadows) and ``segmentation.json`` (the plane, each object's size and distance, each
shadow) to DIR. Bad input prints one line naming the fault and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import KINECT_BOX_PCD, ShadowParams, TabletopParams, find_table_shadows, read_pcd, segment_tabletop
from ..errors import PretouchError
from .figures import plot_segmentation


def summary(seg, shadows) -> dict:
    """The segmentation and shadows as plain data (lengths in metres)."""
    out = {"has_table": seg.has_table, "reason": seg.reason, "valid_points": seg.valid_points}
    if seg.has_table:
        t = seg.table
        out["table"] = {"coefficients": t.coefficients.tolist(), "extent_uv": t.extent.tolist(),
                        "inliers": int(len(t.inliers)), "hull_vertices": int(len(t.hull))}
    out["objects"] = [{"points": len(o), "centroid": o.centroid.tolist(), "distance": o.distance,
                       "size_uvh": (o.table_max - o.table_min).tolist(), "height": float(o.table_max[2])}
                      for o in seg.objects]
    if shadows is not None:
        out["shadows"] = {"reason": shadows.reason, "nodes": int(len(shadows.points)),
                          "used_no_return_pixels": shadows.used_no_return_pixels,
                          "object_shadow": list(shadows.object_shadow),
                          "clusters": [{"nodes": len(c), "centroid": c.centroid.tolist(),
                                        "no_return_nodes": c.no_return_nodes, "nearest_object": c.nearest_object,
                                        "object_distance": c.object_distance} for c in shadows.clusters]}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pretouch.perception", description=__doc__.split("\n")[0])
    ap.add_argument("cloud", help="a PCD file, or 'kinect' for the packaged real frame")
    ap.add_argument("--output", required=True, help="folder for segmentation.png and segmentation.json")
    ap.add_argument("--seed", type=int, default=0, help="RANSAC seed (default 0)")
    ap.add_argument("--cluster-tolerance", type=float, default=TabletopParams().cluster_tolerance,
                    help="Euclidean cluster tolerance [m] (default: the deployed value)")
    ap.add_argument("--base-frame", action="store_true", help="apply the deployed base-frame passthrough limits")
    args = ap.parse_args(argv)
    try:
        cloud = read_pcd(KINECT_BOX_PCD if args.cloud == "kinect" else args.cloud)
        params = TabletopParams.preset("deployed_base_frame" if args.base_frame else "deployed")
        params.cluster_tolerance = args.cluster_tolerance
        seg = segment_tabletop(cloud, params, seed=args.seed)
        shadows = find_table_shadows(cloud, seg, ShadowParams()) if seg.has_table else None
        out = Path(args.output)
        if out.exists() and not out.is_dir():
            raise PretouchError(f"--output must be a folder, got the file {str(out)!r}")
        out.mkdir(parents=True, exist_ok=True)
        plot_segmentation(cloud, seg, shadows, out / "segmentation.png", title=Path(args.cloud).name)
        part = out / f".segmentation.json.{os.getpid()}.part"
        part.write_text(json.dumps(summary(seg, shadows), indent=2))
        os.replace(part, out / "segmentation.json")
    except (PretouchError, ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{len(seg.objects)} objects{'' if seg.reason == '' else ' (' + seg.reason + ')'}; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
