"""Commands of the service: run a worker, bring the embedded stack up, submit and follow studies, the demo."""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parent / "examples"
"""The example specs, package data (a checkout's `examples/` links here), so an installed wheel has them too."""
LONG_STUDY_EVALUATIONS = 10_000


def _worker(args: argparse.Namespace) -> int:
    import logging

    import redis

    from worker import jobs
    from worker.protocol import RUNNER_BACKENDS
    from worker.rqworker import serve
    from worker.runner_config import RunnerFileError, load_runner_file
    from worker.runners import RtabmapSimRunner, configured_runners
    from worker.worlds import WorldDirectory

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    if not 0 <= args.nice <= 19:
        print(f"mogaslam worker: --nice {args.nice}: expected 0 to 19", file=sys.stderr)
        return 2
    os.nice(args.nice)
    url = args.url or _url_from_file(args.url_file) or os.environ.get("REDIS_URL") or "redis://127.0.0.1:6379/0"
    if args.confirm and not sys.stdin.isatty():
        print("mogaslam worker: --confirm needs a terminal to ask at", file=sys.stderr)
        return 2
    try:
        runner_file = load_runner_file(args.runners) if args.runners else None
    except RunnerFileError as exc:
        print(f"mogaslam worker: {exc}", file=sys.stderr)
        return 2
    worlds_dir = args.worlds or os.environ.get("MOGASLAM_WORLDS")
    if worlds_dir and not Path(worlds_dir).is_dir():
        print(f"mogaslam worker: --worlds {worlds_dir}: no such directory", file=sys.stderr)
        return 2
    worlds = WorldDirectory(Path(worlds_dir) if worlds_dir else None)
    runners = configured_runners(runner_file, confirm=args.confirm, worlds=worlds)
    # beside a robot or a Gazebo VM, a worker serves only the runners its file configures, unless told otherwise
    built_in = [name for name in runners if name in RUNNER_BACKENDS]  # the simulated robot, on any back-end
    queues = args.queues or (sorted(runner_file.runners) if runner_file else built_in)
    missing = [q for q in queues if q not in runners]
    if missing:
        print(f"mogaslam worker: no runner configured for queue(s) {', '.join(missing)}", file=sys.stderr)
        return 2
    try:
        connection = redis.Redis.from_url(url)
        refused = _refused_by_server(connection)
    except ValueError as exc:  # not a redis://, rediss:// or unix:// URL
        refused = str(exc)
    if refused:
        print(f"mogaslam worker: {_without_password(url)}: {refused}", file=sys.stderr)
        return 2
    jobs.configure({q: runners[q] for q in queues})
    from slam_runner.sensors.kernels import warm_up

    warm_up()  # compile (or load) the numba kernels before the first job, not during it
    if RtabmapSimRunner.name in queues:
        from slam_runner.sensors.kinect import warm_up as warm_up_renderer

        warm_up_renderer()
    serve(connection, queues, args.worker_class, name=args.name, burst=args.burst)
    return 0


def _url_from_file(path: str | None) -> str | None:
    """The URL a file holds (its first line); None without a file. An unreadable one ends the worker in one line."""
    if path is None:
        return None
    try:
        return Path(path).read_text().strip().splitlines()[0]
    except (OSError, IndexError) as exc:
        raise SystemExit(f"mogaslam worker: --url-file {path}: {getattr(exc, 'strerror', None) or 'empty'}") from None


def _refused_by_server(connection) -> str | None:
    """Why the server turns this worker away for good (wrong user or password, no permission), or None. A server
    that is merely unreachable is not a refusal: the worker waits for it (serve's backoff)."""
    import redis

    try:
        connection.ping()
    except redis.exceptions.AuthenticationError as exc:  # a ConnectionError subclass: checked first
        return f"authentication refused ({exc})"
    except redis.exceptions.ConnectionError:
        return None
    except redis.exceptions.ResponseError as exc:
        return f"refused by the server ({exc})"
    return None


def _without_password(url: str) -> str:
    """The URL as it may be printed: any password replaced by ***."""
    from urllib.parse import urlsplit

    parts = urlsplit(url)
    if not parts.password:
        return url
    return parts._replace(netloc=parts.netloc.replace(f":{parts.password}@", ":***@", 1)).geturl()


def add_worker(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("worker", help="run an rq worker that evaluates candidates")
    p.add_argument("--url", help="Redis/Valkey URL (default: $REDIS_URL, else redis://127.0.0.1:6379/0)")
    p.add_argument(
        "--url-file",
        metavar="FILE",
        help="read the URL from this file (as `mogaslam up` writes it, 0600), so no password is on a command line",
    )
    p.add_argument(
        "--runners",
        metavar="FILE",
        help="this machine's runner configuration (YAML): command and "
        "rtabmap runners; default: the built-in simulator only",
    )
    p.add_argument(
        "--queues",
        nargs="+",
        metavar="RUNNER",
        help="runners to serve (default: those of --runners, else the simulator)",
    )
    p.add_argument(
        "--worlds",
        metavar="DIR",
        help="this machine's world files (NAME.yaml, e.g. from `mogaslam world from-map`): a study's "
        "simulator.world may name them (default: $MOGASLAM_WORLDS)",
    )
    p.add_argument(
        "--confirm", action="store_true", help="robot runners: ask a person to place the robot before each run"
    )
    p.add_argument(
        "--worker-class",
        choices=("simple", "fork"),
        default="simple",
        help="simple: jobs run in the worker process (measured fastest); fork: a work horse per job",
    )
    p.add_argument(
        "--nice",
        type=int,
        default=0,
        metavar="N",
        help="lower this worker's CPU priority by N (0–19) so an API and controller on the same machine answer "
        "first (`mogaslam up` uses 5)",
    )
    p.add_argument("--name", help="worker name (default: rq's)")
    p.add_argument("--burst", action="store_true", help="exit when the queues are empty")
    p.set_defaults(handler=_worker)


def _controller(args: argparse.Namespace) -> int:
    import redis

    from api.controller import Controller
    from api.settings import Settings

    settings = Settings()
    connection = redis.Redis.from_url(settings.redis_url)
    controller = Controller(connection, settings)
    controller.start()
    print(f"mogaslam controller: advancing the studies in {_redacted(settings.redis_url)}", flush=True)
    try:
        _wait_for_signal()
    finally:
        controller.stop()
        controller.release_leases()
    return 0


def _redacted(url: str) -> str:
    from urllib.parse import urlsplit

    parts = urlsplit(url)
    return url.replace(f":{parts.password}@", ":***@") if parts.password else url


def add_controller(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "controller",
        help="advance studies without serving HTTP (beside API processes run with MOGASLAM_CONTROLLER=false)",
        description="The study controller on its own: collects outcomes, ranks, enqueues the next generation. "
        "`mogaslam up` runs one beside its API, so that ranking a generation never holds up an HTTP reply (one "
        "Python process, one GIL). Several may run: leases share the studies. Settings from the environment "
        "(REDIS_URL, MOGASLAM_CONTROLLER_INTERVAL_S, ...).",
    )
    p.set_defaults(handler=_controller)


def _wait_for_signal() -> None:
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    stop.wait()


def _up(args: argparse.Namespace) -> int:
    from mogaslam.embedded import Stack

    worlds = Path(args.worlds).expanduser().resolve() if args.worlds else None
    if worlds is not None and not worlds.is_dir():
        print(f"mogaslam up: --worlds {args.worlds}: no such directory", file=sys.stderr)
        return 2
    stack = Stack(
        home=Path(args.home),
        api_port=args.port,
        workers=args.workers,
        valkey_port=args.valkey_port,
        valkey_listen=tuple(args.valkey_listen),
        worlds=worlds,
    )
    try:
        stack.start()
    except (RuntimeError, TimeoutError) as exc:
        stack.stop()
        print(f"mogaslam up: {exc}", file=sys.stderr)
        return 2
    where = "the server of $REDIS_URL" if os.environ.get("REDIS_URL") else f"Valkey (data in {stack.home}/valkey)"
    print(
        f"mogaslam is up: API {stack.api_url} (docs at {stack.api_url}/docs), {where}, "
        f"{stack.workers} worker(s){f' with the worlds in {worlds}' if worlds else ''}; logs in {stack.home}/logs. "
        "Ctrl-C stops it.\n"
        f"  credentials (API token, Valkey users) in {stack.home}/credentials.json (0600); this machine's CLI "
        "uses them by itself.",
        flush=True,
    )
    here, *elsewhere = stack.worker_url_files or [None]  # the files hold the password; this output never does
    if here is not None:
        print(f"  more workers on this machine: mogaslam worker --url-file {here}", flush=True)
    for path in elsewhere:
        print(
            f"  workers on other machines: copy {path} (0600) there, then mogaslam worker --url-file FILE", flush=True
        )
    stop = threading.Event()
    supervisor = threading.Thread(
        target=stack.supervise, args=(stop, lambda line: print(f"mogaslam up: {line}", flush=True)), daemon=True
    )
    supervisor.start()
    try:
        _wait_for_signal()
    finally:
        stop.set()
        supervisor.join(timeout=10)
        stack.stop()
    return 0


def add_up(sub: argparse._SubParsersAction) -> None:
    from mogaslam.embedded import DEFAULT_HOME

    p = sub.add_parser("up", help="start Valkey (AOF on), the API on 127.0.0.1 and N workers on this machine")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers to start (default: one per core)")
    p.add_argument("--port", type=int, default=8000, help="the API's port on 127.0.0.1 (default 8000; 0: any free one)")
    p.add_argument("--home", default=str(DEFAULT_HOME), help="data and logs directory (default ~/.mogaslam)")
    p.add_argument(
        "--valkey-listen",
        action="append",
        default=[],
        metavar="ADDRESS",
        help="an address of this machine (besides loopback) where the embedded Valkey listens, for workers on other "
        "machines (password-protected users only); repeatable",
    )
    p.add_argument("--valkey-port", type=int, help="the embedded Valkey's port (default: the first free from 16379)")
    p.add_argument(
        "--worlds",
        metavar="DIR",
        help="a directory of world files (NAME.yaml, e.g. from `mogaslam world from-map`) the workers offer by name",
    )
    p.set_defaults(handler=_up)


def _client(args: argparse.Namespace):
    from mogaslam.client import Client

    return Client(args.api, token=_token(args))


def _token(args: argparse.Namespace) -> str | None:
    """--token, else $MOGASLAM_TOKEN, else the one `mogaslam up` keeps in its home (read when asked: a stack
    started beside this command writes it only once it is up)."""
    from mogaslam.credentials import api_token_from_home
    from mogaslam.embedded import DEFAULT_HOME

    return args.token or os.environ.get("MOGASLAM_TOKEN") or api_token_from_home(DEFAULT_HOME)


def _api_argument(p: argparse.ArgumentParser) -> None:
    from mogaslam.client import DEFAULT_API

    default = os.environ.get("MOGASLAM_API", DEFAULT_API)
    source = "$MOGASLAM_API" if "MOGASLAM_API" in os.environ else "built in"
    p.add_argument("--api", default=default, help=f"the API's URL (default: {default}, {source})")
    p.add_argument(
        "--token",
        help="the API's bearer token (default: $MOGASLAM_TOKEN, else the one `mogaslam up` keeps in its home)",
    )


def _submit(args: argparse.Namespace) -> int:
    from mogaslam.client import load_spec

    client = _client(args)
    spec = load_spec(Path(args.spec))
    if args.world_file:
        spec = with_inline_world(spec, Path(args.world_file))
    _print_size(spec)
    client.wait_until_up(args.wait_for_api)
    if client.token is None:  # `mogaslam up & mogaslam submit …` on a new home: the token exists now
        client.authorize(_token(args))
    study = client.submit(spec)
    if not args.watch:
        print(f"submitted study {study}", flush=True)
        return 0
    return _watch_to_end(client, study, f"submitted study {study}")


def _watch_to_end(client, study: str, first_line: str | None = None) -> int:
    """Follow a study until it stops: 0 when it finished, 1 when it failed or was cancelled, 130 on Ctrl-C
    (which leaves it running, and says so)."""
    from mogaslam.client import print_front, print_status, still_running, watch

    try:
        if first_line:
            print(first_line, flush=True)
        final = watch(client, study)
    except KeyboardInterrupt:
        still_running(study)
        return 130
    print_status(final)
    if final["status"] != "finished":
        return 1
    print_front(client, study)
    return 0


def with_inline_world(spec: dict, path: Path) -> dict:
    """The spec with the world file's content as its simulator world (the API validates and bounds it)."""
    import yaml

    from mogaslam.client import ApiError

    try:
        world = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ApiError(f"--world-file {path}: {str(exc).splitlines()[0]}") from None
    if not isinstance(world, dict):
        raise ApiError(f"--world-file {path}: not a world (a YAML mapping)")
    world.pop("source_map", None)  # a path on this machine: the workers compare with it only for their own files
    runner = dict(spec.get("runner") or {})
    runner["simulator"] = {**(runner.get("simulator") or {}), "world": world}
    return {**spec, "runner": runner}


def _print_size(spec: dict) -> None:
    """How many evaluations the spec asks for, before it is sent: a thesis-sized study runs for hours."""
    from pydantic import ValidationError

    from api.schemas import StudyCreate

    try:
        evaluations = StudyCreate.model_validate(spec).expected_evaluations()
    except ValidationError:
        return  # the API's 422 names the field
    print(f"{spec.get('name', 'the study')}: {evaluations:,} evaluations", flush=True)
    if evaluations > LONG_STUDY_EVALUATIONS:
        print(
            "  a long study (the demo is 1,200): on 2 cores expect hours; `mogaslam status` shows its throughput and "
            "ETA once it runs, `mogaslam cancel ID` stops it",
            flush=True,
        )


def add_submit(sub: argparse._SubParsersAction) -> None:
    from mogaslam.client import API_WAIT_S

    p = sub.add_parser("submit", help="POST a study spec (YAML) to the API")
    p.add_argument("spec", help="the study spec, a YAML file (see examples/)")
    p.add_argument("--watch", action="store_true", help="follow it to the end (Ctrl-C leaves it running)")
    p.add_argument(
        "--wait-for-api",
        type=float,
        default=API_WAIT_S,
        metavar="SECONDS",
        help=f"how long to wait for an API that is starting (default {API_WAIT_S:.0f}; 0: do not wait)",
    )
    p.add_argument(
        "--world-file",
        metavar="WORLD.yaml",
        help="send this world file inline as the spec's runner.simulator.world (e.g. from `mogaslam world "
        "from-map`), so workers need no copy of it; its source_map stays here",
    )
    _api_argument(p)
    p.set_defaults(handler=_submit)


def _status(args: argparse.Namespace) -> int:
    from mogaslam.client import print_status

    client = _client(args)
    if args.watch:
        if not args.id:
            raise SystemExit("mogaslam status: --watch follows one study: name its id")
        return _watch_to_end(client, args.id)
    for study in [args.id] if args.id else [s["id"] for s in client.studies()]:
        print_status(client.study(study))
    return 0


def add_status(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("status", help="one study's progress, or every study's")
    p.add_argument("id", nargs="?", help="the study's id (default: every study)")
    p.add_argument("--watch", action="store_true", help="follow the study to its end (Ctrl-C leaves it running)")
    _api_argument(p)
    p.set_defaults(handler=_status)


def _results(args: argparse.Namespace) -> int:
    from mogaslam.client import dump, print_generation

    client = _client(args)
    status = client.study(args.id)
    done = status["generations_done"]
    if done == 0:
        print("mogaslam results: no generation has finished yet", file=sys.stderr)
        return 1
    generation = -1 if args.generation is None else args.generation
    if not -done <= generation < done:
        print(
            f"mogaslam results: generations 0–{done - 1} have finished (or -1 … -{done} from the last)", file=sys.stderr
        )
        return 2
    generation %= done  # -1: the last finished generation, as Python counts from the end
    record = client.generation(args.id, generation)
    if args.json:
        print(dump(record))
    else:
        print_generation(record)
    return 0


def add_results(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("results", help="a finished generation's ranked pool (default: the last)")
    p.add_argument("id", help="the study's id")
    p.add_argument("--generation", type=int, help="which generation: 0, 1, … or -1 for the last, -2 … (default: -1)")
    p.add_argument("--json", action="store_true", help="print the generation's record as JSON")
    _api_argument(p)
    p.set_defaults(handler=_results)


FIGURES = ("fittest", "pareto", "hypervolume", "parameters", "maps")


def _write_report(client, study: str, out: Path) -> str:
    """report.md and the figures of a study into `out`; returns the Markdown."""
    markdown = client.get_bytes(f"/studies/{study}/report?format=md").decode()
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text(markdown)
    for name in FIGURES:
        (out / f"{name}.png").write_bytes(client.get_bytes(f"/studies/{study}/plots/{name}.png"))
    return markdown


def _report(args: argparse.Namespace) -> int:
    from mogaslam.client import dump

    client = _client(args)
    if args.json:
        print(dump(client.get_json(f"/studies/{args.id}/report")))
    elif args.out:
        print(_write_report(client, args.id, Path(args.out)))
        print(f"wrote {Path(args.out) / 'report.md'} and {', '.join(FIGURES)} (.png)")
    else:
        print(client.get_bytes(f"/studies/{args.id}/report?format=md").decode())
    return 0


def add_report(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="a study's thesis-style report (Markdown), and its figures with --out")
    p.add_argument("id", help="the study's id")
    p.add_argument("--out", help="directory for report.md and the figures (PNG)")
    p.add_argument("--json", action="store_true", help="the report's data as JSON instead of Markdown")
    _api_argument(p)
    p.set_defaults(handler=_report)


def _cancel(args: argparse.Namespace) -> int:
    _client(args).cancel(args.id)
    print(f"study {args.id}: cancelling (its running jobs finish, nothing new starts; what it recorded stays)")
    return 0


def add_cancel(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("cancel", help="stop a running study (what it has recorded stays)")
    p.add_argument("id", help="the study's id")
    _api_argument(p)
    p.set_defaults(handler=_cancel)


def _validate(args: argparse.Namespace) -> int:
    from mogaslam.client import watch_validation

    client = _client(args)
    spec = {
        "runner": {"name": "simulator", "simulator": {"world": args.world, "odometry": args.odometry}},
        "repeats": args.repeats,
        **({"generation": args.generation} if args.generation is not None else {}),
    }
    validation = client.validate(args.id, spec)
    print(f"validation {validation['id']} of study {args.id}, generation {validation['generation']}", flush=True)
    if not args.wait:
        return 0
    print(watch_validation(client, args.id, validation["id"]))
    failed = [r for r in client.validation(args.id, validation["id"])["runs"] if r["error"]]
    return _report_failures([f"{r['role']} #{r['candidate']} run {r['repeat'] + 1}: {r['error']}" for r in failed])


def _report_failures(lines: list[str], shown: int = 10) -> int:
    """Failed runs on stderr (the first `shown`) and the exit code: 1 if any run failed."""
    for line in lines[:shown]:
        print(f"  failed: {line}", file=sys.stderr)
    if len(lines) > shown:
        print(f"  … and {len(lines) - shown} more failed runs", file=sys.stderr)
    return 1 if lines else 0


def add_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate", help="run a study's default, best and worst again on another world (the thesis's Table 23)"
    )
    p.add_argument("id", help="the study's id")
    p.add_argument("--world", default="qbot2_room", help="the world to validate on (default qbot2_room)")
    p.add_argument("--odometry", choices=("gazebo", "kobuki"), default="kobuki", help="odometry model (kobuki)")
    p.add_argument("--repeats", type=int, default=3, help="runs per candidate (default 3)")
    p.add_argument("--generation", type=int, help="whose best and worst (default: the last finished)")
    p.add_argument("--wait", action="store_true", help="wait for the runs and print the table")
    _api_argument(p)
    p.set_defaults(handler=_validate)


def _verify(args: argparse.Namespace) -> int:
    from mogaslam.client import watch_verification

    client = _client(args)
    spec = {"seeds": args.seeds, "worlds": args.world or []}
    spec |= {"candidate": args.candidate} if args.candidate is not None else {}
    spec |= {"runner": args.runner} if args.runner else {}
    started = client.verify(args.id, spec)
    print(
        f"verification {started['id']} of study {args.id}: candidate #{started['candidate']} and the defaults on "
        f"{len(started['seeds'])} held-out seeds each, {started['runs_total']} runs ({started['runner']})",
        flush=True,
    )
    if args.no_wait:
        return 0
    return print_verification(client, args.id, watch_verification(client, args.id, started["id"]))


def print_verification(client, study: str, verification: dict) -> int:
    """The verification's table and its verdict line; 1 when a run failed for good or a world got no verdict."""
    from api.verification import VerificationPublic

    public = VerificationPublic.model_validate(verification)
    print(client.get_bytes(f"/studies/{study}/verifications/{public.id}?format=md").decode())
    print(public.verdict_line())
    failed = _report_failures([f"{r.world} seed {r.seed} ({r.role}): {r.error}" for r in public.runs if r.error])
    return 1 if failed or any(v.pairs == 0 for v in public.verdicts) else 0


def add_verify(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "verify",
        help="the recommendation against the defaults on held-out seeds: better, worse or not distinguishable",
    )
    p.add_argument("id", help="the study's id")
    p.add_argument("--candidate", type=int, help="the candidate to verify (default: the recommended one)")
    p.add_argument("--seeds", type=int, default=20, help="held-out seeds, each running both sets (default 20)")
    p.add_argument(
        "--world", action="append", metavar="W", help="a further world to verify on (repeatable; the study's own first)"
    )
    p.add_argument("--runner", help="the runner of the runs (default: the study's; e.g. rtabmap_sim)")
    p.add_argument("--no-wait", action="store_true", help="start it and return (default: wait and print the verdict)")
    _api_argument(p)
    p.set_defaults(handler=_verify)


def _export(args: argparse.Namespace) -> int:
    from urllib.parse import urlencode

    query = {"format": args.format, **({"candidate": args.candidate} if args.candidate is not None else {})}
    text = _client(args).get_bytes(f"/studies/{args.id}/export?{urlencode(query)}").decode()
    if args.out:
        Path(args.out).write_text(text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0


def add_export(sub: argparse._SubParsersAction) -> None:
    from api.export import FORMATS

    p = sub.add_parser("export", help="a candidate's parameters as a file RTAB-Map or rtabmap_ros reads")
    p.add_argument("id", help="the study")
    p.add_argument("--candidate", type=int, help="a candidate id (default: the last generation's fittest)")
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="rtabmap-ini",
        help="rtabmap-ini (rtabmap -c FILE), ros-params (ROS 2 --params-file), launch-args (ROS 1 rtabmap_args)",
    )
    p.add_argument("--out", help="write to this file instead of standard output")
    _api_argument(p)
    p.set_defaults(handler=_export)


def _demo(args: argparse.Namespace) -> int:
    from mogaslam.client import Client, load_spec, print_front, print_status, watch
    from mogaslam.embedded import Stack

    spec_path = Path(args.spec)
    spec = load_spec(spec_path) | ({"generations": args.generations} if args.generations else {})
    home = Path(tempfile.mkdtemp(prefix="mogaslam-demo-"))
    where = f"127.0.0.1:{args.port}" if args.port else "a free port"
    print(
        f"Starting the embedded stack (Valkey, API on {where}, {args.workers} workers; a fresh install first "
        "compiles the simulator's kernels, about a minute)...",
        flush=True,
    )
    stack = Stack(home=home, api_port=args.port, workers=args.workers)
    keep_logs = False
    try:
        try:
            stack.start()
        except (RuntimeError, TimeoutError) as exc:
            print(f"mogaslam demo: {exc}", file=sys.stderr)
            keep_logs = True
            return 2
        client = Client(stack.api_url, token=stack.api_token)
        study = client.submit(spec)
        print(
            f"Submitted the demo study {study} ({spec_path.name}): setup {spec.get('setup')}, "
            f"{spec.get('ranking', 'dr').upper()} ranking, population {spec.get('population')}, "
            f"{spec.get('generations')} generations, simulated TurtleBot2 in the thesis's RoboticsLab.",
            flush=True,
        )
        final = watch(client, study)
        print_status(final)
        if final["status"] != "finished":
            print(f"mogaslam demo: the study {final['status']}; its workers' logs stay in {home}/logs", file=sys.stderr)
            keep_logs = True
            return 1
        print_front(client, study)
        verdict = _verify_demo(client, study, args.verify_seeds)
        out = Path(args.report_dir)
        _write_report(client, study, out)
        print(
            f"\nThe report (default / best / worst; do the proxies track the truth?) and its figures: "
            f"{out}/report.md, {', '.join(f'{n}.png' for n in FIGURES)}"
        )
        print(
            "\nWhere to look next:\n"
            "  mogaslam run --world roboticslab --mode noisy --odometry kobuki --out runs/one\n"
            "      one mapping run: map.png shows the map with the true and estimated paths\n"
            "  mogaslam up   (keeps the stack running), then in another shell:\n"
            "      mogaslam submit examples/setup3_dr.yaml --watch   (a thesis run at Table 12's size)\n"
            f"      the dashboard: {stack.api_url}/   the API: {stack.api_url}/docs\n"
            "  README.md: your building, real RTAB-Map, more machines; docs/design.md: every detail"
        )
        if verdict:
            print(f"\n{verdict}")
    finally:
        stack.stop()
        if not keep_logs:  # a stack that failed to start keeps its logs for the reader
            shutil.rmtree(home, ignore_errors=True)
    return 0


def _verify_demo(client, study: str, seeds: int) -> str | None:
    """The demo's last step: its recommendation and the defaults on held-out seeds; the verdict line."""
    from api.verification import VerificationPublic
    from mogaslam.client import watch_verification

    if seeds == 0:
        return None
    print(f"\nVerifying the recommendation against the defaults on {seeds} held-out seeds...", flush=True)
    started = client.verify(study, {"seeds": seeds})
    return VerificationPublic.model_validate(watch_verification(client, study, started["id"])).verdict_line()


def add_demo(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="bring the embedded stack up, run the demo study to the end, print results")
    p.add_argument("--spec", default=str(EXAMPLES / "demo.yaml"), help="the study spec (default: examples/demo.yaml)")
    p.add_argument("--report-dir", default="mogaslam-demo", help="where the report and figures go (mogaslam-demo)")
    p.add_argument("--generations", type=int, help="run this many generations instead of the spec's (a quick look)")
    p.add_argument(
        "--verify-seeds", type=int, default=20, help="held-out seeds to verify the recommendation on (20; 0: skip)"
    )
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers to start (default: one per core)")
    p.add_argument("--port", type=int, default=8000, help="the API's port on 127.0.0.1 (default 8000; 0: any free one)")
    p.set_defaults(handler=_demo)
