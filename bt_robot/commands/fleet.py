"""bt-robot fleet: N robots in N generated homes sharing general knowledge on one SPARQL server."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "fleet"
HELP = "run N robots in N generated homes that share what people confirm on one SPARQL 1.1 server"
DESCRIPTION = ("Runs N robots, each in its own generated home with its own run directory RUN_DIR/home_<i>, "
               "session by session; the general facts people confirm go to a shared graph on one SPARQL 1.1 "
               "server (--serve: oxigraph serve started in RUN_DIR; --server: any endpoint), with provenance "
               "naming the home; each home's experience stays in its own knowledge base. See docs/fleet.md.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``bt-robot fleet``."""
    from bt_robot.commands._bounds import endpoint, integer, number, seed

    p.add_argument("--homes", type=int, required=True, help="how many homes (robots; at most 32 with --join)")
    p.add_argument("--sessions", type=integer(1, 10_000), default=3, help="learning sessions each home runs (default 3)")
    p.add_argument("--run-dir", type=Path, required=True, help="the fleet's directory (home_<i>/, summary, report)")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--serve", action="store_true", help="start `oxigraph serve` on 127.0.0.1 in RUN_DIR/server")
    where.add_argument("--server", metavar="URL", type=endpoint, help="a SPARQL 1.1 query URL (its update URL: /query -> /update)")
    p.add_argument("--ray", metavar="ADDRESS",
                   help="run each home on its own Ray actor: `local` starts a Ray instance on this machine (stopped "
                        "at the end), `auto` or HOST:PORT connects to a running cluster (pip install 'bt-robot[ray]'; "
                        "RUN_DIR and this venv must be on a file system the workers share)")
    p.add_argument("--no-render", action="store_true", help="physics-only worlds: no rendering, ray-cast detector")
    p.add_argument("--seed", type=seed, default=0, help="home i is generated and run with seed SEED+i (default 0)")
    p.add_argument("--objects", type=integer(1, 1000), default=30, help="objects per generated home (default 30)")
    p.add_argument("--restart-delay", type=number(0.0, 3600.0), default=2.0,
                   help="--serve: seconds before a server that died is restarted on its directory (default 2)")
    p.add_argument("--facts-per-session", type=int, help="each robot's new facts per session (bt-robot run's option)")
    p.add_argument("--join", type=int, default=0, metavar="J",
                   help="J more homes join once the first HOMES have run every session; they start with the whole "
                        "pool (default 0)")
    p.add_argument("--no-pool", action="store_true",
                   help="homes share their facts but do not train on the others' (each learns alone)")


def run(args: argparse.Namespace) -> int:
    """Run ``bt-robot fleet``; the exit code."""
    from bt_robot.fleet.runner import FleetConfig, run_fleet

    extra = [] if args.facts_per_session is None else ["--facts-per-session", str(args.facts_per_session)]
    cfg = FleetConfig(homes=args.homes, sessions=args.sessions, run_dir=args.run_dir, server=args.server,
                      serve=args.serve, ray=args.ray, no_render=args.no_render, seed=args.seed, objects=args.objects,
                      restart_delay=args.restart_delay, run_args=extra, join=args.join, pool=not args.no_pool)
    s = run_fleet(cfg, log=lambda m: print(m, flush=True))
    joined = f" (+{s['joined']} joined)" if s["joined"] else ""
    print(f"done: {s['homes']} homes{joined} x {s['sessions']} sessions, {s['shared_facts']} shared facts, "
          f"{s['wall_seconds']} s; report: {args.run_dir / 'report.md'}")
    return 0
