"""``bt-robot scene``: check, generate and look at apartment scene files."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "scene"
HELP = "check, generate or snapshot an apartment scene file"
DESCRIPTION = ("Scene files describe the simulated apartment (rooms, doors, furniture, objects, dock); "
               "format in docs/world.md.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot scene``."""
    sub = parser.add_subparsers(dest="scene_command", metavar="ACTION", required=True)
    p = sub.add_parser("check", help="validate a scene file and summarise it", allow_abbrev=False)
    p.add_argument("file", help="a scene file, or the name of one in scenes/ (default, small, changing)")
    p.add_argument("--places", action="store_true", help="also build the navigation grid and list the places")
    p = sub.add_parser("generate", help="sample an apartment from the household graph and write it",
                       allow_abbrev=False)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--objects", type=int, default=30, help="objects from the household graph (default 30)")
    p.add_argument("--unknown", type=int, default=2, help="objects of classes the graph does not know (default 2)")
    p.add_argument("-o", "--output", type=Path, required=True)
    p = sub.add_parser("snapshot", help="render the robot's view and a top view with detections into a PNG",
                       allow_abbrev=False)
    p.add_argument("file", help="a scene file, or the name of one in scenes/ (default, small, changing)")
    p.add_argument("--session", type=int, default=1,
                   help="the household as it is in this learning session (things that 'arrive' later are away before)")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.add_argument("--at", default=None, help="place to stand at (default: the first furniture front)")
    p.add_argument("--robot", default="tiago_pro", help="tiago_pro (default), tiago or none")
    p.add_argument("--no-render", action="store_true", help="physics-only mode: ray-cast detector, no image")
    p.add_argument("--seed", type=int, default=0)


def _check_output(path: Path) -> None:
    from bt_robot.errors import UserError

    if path.is_dir():
        raise UserError(f"-o {path}: a directory; give a file name such as {path / 'scene.yaml'}")
    blocker = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise UserError(f"-o {path}: {blocker} is a file, so {path.name} cannot be written under it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"-o {path}: its folder cannot be made ({exc.strerror})") from None


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot scene``; the exit code."""
    from bt_robot.errors import UserError
    from bt_robot.world.scene import generate_scene, load_scene, resolve_scene, save_scene

    if args.scene_command in ("check", "snapshot"):
        args.file = resolve_scene(args.file)
    if args.scene_command == "check":
        from bt_robot.world.nav import NavGrid
        from bt_robot.world.robot import robot_model

        spec = load_scene(args.file)
        print(spec.summary())
        grid = NavGrid(spec, robot_model("tiago_pro").radius)  # every room and furniture front from the dock
        cut = grid.unreachable("dock")
        if args.places:
            dock = grid.places["dock"].pose
            for name, pl in grid.places.items():
                ok = name not in dict(cut)
                print(f"  place {name:18s} ({pl.pose.x:5.2f}, {pl.pose.y:5.2f}) {'reachable' if ok else 'UNREACHABLE'}")
        if cut:
            why: dict[str, list[str]] = {}
            for name, reason in cut:
                why.setdefault(reason, []).append(name)
            raise UserError(f"{args.file}: {len(cut)} of {len(grid.places) - 1} places cannot be reached from the "
                            f"dock: {', '.join(n for n, _ in cut)} ("
                            + "; ".join(f"{', '.join(names)}: {reason}" for reason, names in why.items()) + ")")
        print(f"{args.file}: OK ({len(grid.places) - 1} places, each reachable from the dock)")
        return 0
    if args.scene_command == "generate":
        from bt_robot.world.scene_io import MAX_OBJECTS

        for flag, value in (("--objects", args.objects), ("--unknown", args.unknown)):
            if not 0 <= value <= MAX_OBJECTS:
                raise UserError(f"{flag} {value}: give a number of objects from 0 to {MAX_OBJECTS}")
        _check_output(args.output)  # a directory, or a folder that cannot be made: said before the work
        spec = generate_scene(args.seed, n_objects=args.objects, n_unknown=args.unknown)
        try:
            save_scene(spec, args.output)
        except OSError as exc:
            raise UserError(f"-o {args.output}: cannot be written ({exc.strerror})") from None
        load_scene(args.output)  # what we write must load
        print(spec.summary())
        print(f"wrote {args.output}")
        return 0
    if args.scene_command == "snapshot":
        from bt_robot.world.api import WorldConfig, make_world
        from bt_robot.world.draw import snapshot

        spec = load_scene(args.file)
        if args.session < 1:
            raise UserError(f"--session must be at least 1, got {args.session}")
        _check_output(args.output)  # before the world is built: a place the image cannot go is said now
        world = make_world(spec, WorldConfig(render=not args.no_render, robot=args.robot, seed=args.seed))
        try:
            if args.session > 1:
                world.set_session(args.session)
            at = args.at or (spec.locations[0].name if spec.locations else spec.rooms[0].name)
            dock = world.robot_pose()
            world.start_navigation(at)
            n = 0
            while world.navigating:
                world.step(0.25)
                n += 1
                if n > 20000:
                    raise UserError(f"the robot did not reach {at!r}")
            dets = world.look()
            args.output.parent.mkdir(parents=True, exist_ok=True)
            snapshot(world, dets, args.output, f"{spec.name}: from the dock ({dock.x:.1f}, {dock.y:.1f}) to {at}"
                     + (f", session {args.session}" if args.session > 1 else ""))
            for d in dets:
                print(f"  {d.label:16s} {str(d.instance):16s} conf {d.confidence:.2f} area {d.pixel_area:5d} "
                      f"{d.relation or '-'} {d.location or '-'} in {d.room or '-'}")
            print(f"wrote {args.output} ({len(dets)} detections at {at})")
        finally:
            world.close()
        return 0
    raise UserError(f"unknown scene action {args.scene_command!r}")
