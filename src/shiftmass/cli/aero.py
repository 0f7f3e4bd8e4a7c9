"""``shiftmass aero build MESH --out DB.nc`` and ``shiftmass aero figure DB.nc``: mesh aerodynamic database.

``build`` reads and checks a mesh (STL/OBJ, any stated unit; every bad mesh gives one message naming the
file and the first bad facet, exit 2), tabulates its shadowed Sentman loads over the flow angles and speed
ratio (``shiftmass.models.aero.mesh_database``) and writes netCDF with the mesh hash and settings.
``figure`` plots coefficient maps, the static stability derivatives about a CoM and the trim CoM offset.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _materials(path: Path | None):
    if path is None:
        return None
    import tomllib

    if not path.is_file():
        raise FileNotFoundError(f"materials table {path} does not exist")
    try:
        table = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    return table.get("materials", table)


def _com(text: str):
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give the CoM as x,y,z in metres") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"{text!r}: give the CoM as x,y,z in metres")
    return values


def register(subparsers) -> None:
    parser = subparsers.add_parser("aero", help="mesh aerodynamic database (build, figure)")
    commands = parser.add_subparsers(dest="aero_command", metavar="ACTION", required=True)
    build = commands.add_parser("build", help="tabulate the shadowed Sentman loads of a mesh")
    build.add_argument("mesh", type=Path, help="mesh file (.stl binary/ASCII or .obj)")
    build.add_argument("--out", type=Path, required=True, help="database file to write (netCDF)")
    build.add_argument("--unit", default="m", help="length unit of the file: m, mm, cm, km, in, ft (default m)")
    build.add_argument("--step-deg", type=float, default=5.0, help="flow-angle grid step (deg, divides 180)")
    build.add_argument("--speed-ratios", default=None,
                       help="comma-separated speed-ratio grid (default 10 values from 1.5 to 20)")
    build.add_argument("--resolution", type=int, default=None, help="shadow rasterisation pixels across the mesh")
    build.add_argument("--materials", type=Path, default=None,
                       help="TOML side table [materials.GROUP] accommodation = .., wall_temperature_k = ..")
    build.add_argument("--open", action="store_true", help="admit open sheets (no watertightness check)")
    build.set_defaults(handler=_build)
    figure = commands.add_parser("figure", help="coefficient maps, stability derivatives, trim CoM offset")
    figure.add_argument("database", type=Path, help="database written by `shiftmass aero build`")
    figure.add_argument("--com", type=_com, default=[0.0, 0.0, 0.0], help="CoM x,y,z in mesh axes (m)")
    figure.add_argument("--accommodation", type=float, default=0.9, help="energy accommodation (default 0.9)")
    figure.add_argument("--speed-ratio", type=float, default=7.9, help="atomic-oxygen speed ratio (default 7.9)")
    figure.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    figure.set_defaults(handler=_figure)


def _build(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from shiftmass.models.aero import mesh as mesh_model
    from shiftmass.models.aero import mesh_database

    resolution = mesh_model.DEFAULT_RESOLUTION if args.resolution is None else args.resolution
    mesh = mesh_model.load_mesh(args.mesh, args.unit, _materials(args.materials), not args.open, resolution)
    speeds = mesh_database.DEFAULT_SPEED_RATIOS
    if args.speed_ratios is not None:
        try:
            speeds = [float(x) for x in args.speed_ratios.split(",")]
        except ValueError:
            raise ValueError(f"--speed-ratios {args.speed_ratios!r}: give comma-separated numbers") from None
    if not args.out.parent.is_dir():
        raise FileNotFoundError(f"--out {args.out}: folder {args.out.parent} does not exist")
    print(f"{args.mesh}: {mesh.faces.shape[0]} facets, {len(mesh.group_names)} group(s) {list(mesh.group_names)}, "
          f"extent {mesh.extent:.4g} m, {'convex' if mesh.convex else 'non-convex (shadowing on)'}, "
          f"sha256 {mesh.hash[:12]}", file=sys.stderr)
    start = time.perf_counter()
    db = mesh_database.build(mesh, args.step_deg, np.asarray(speeds, dtype=float))
    db.save(args.out)
    print(f"wrote {args.out}: {db.values.shape[1]} x {db.values.shape[2]} angles x {db.values.shape[0]} speed "
          f"ratios x {db.values.shape[3]} parts in {time.perf_counter() - start:.1f} s")
    return 0


def _figure(args: argparse.Namespace) -> int:
    from shiftmass.analyses.mesh_database_figures import run

    if not args.database.is_file():
        raise FileNotFoundError(f"database {args.database} does not exist")
    for path in run(args.database, args.out, args.com, speed_ratio=args.speed_ratio,
                    accommodation=args.accommodation):
        print(path)
    return 0
