"""The HTTP client side of the CLI: submit a study, watch it, print its status and results."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, TextIO

import httpx
import yaml
from tqdm import tqdm

# Every printer takes `out=None` and reads sys.stdout (or stderr) when called, not when imported, so a redirected
# or captured stream is the one written to.
DEFAULT_API = "http://127.0.0.1:8000"
API_WAIT_S = 60.0
"""How long `submit` waits for an API that does not answer yet (one that is starting takes a few seconds)."""


class ApiError(RuntimeError):
    pass


class Client:
    def __init__(self, base_url: str = DEFAULT_API, timeout_s: float = 30.0, token: str | None = None) -> None:
        self.http = httpx.Client(base_url=base_url, timeout=timeout_s)
        self.token: str | None = None
        self.authorize(token)

    def authorize(self, token: str | None) -> None:
        """Send `token` as the bearer from now on (None: no token)."""
        self.token = token or None
        if self.token:
            self.http.headers["Authorization"] = f"Bearer {self.token}"

    def _request(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        try:
            return self.http.request(method, path, **kwargs)
        except httpx.ConnectError:
            raise ApiError(self._nobody_answers()) from None
        except httpx.HTTPError as exc:
            raise ApiError(f"cannot reach the API at {self.http.base_url} ({exc})") from None

    def _nobody_answers(self) -> str:
        return (
            f"no mogaslam API answers at {self.http.base_url}: start one with `mogaslam up` "
            "(or name another with --api / $MOGASLAM_API)"
        )

    def wait_until_up(self, limit_s: float = API_WAIT_S, out: TextIO | None = None) -> None:
        """Until the API answers /healthz, at most `limit_s`: `mogaslam up & mogaslam submit …` starts both at
        once, and the API takes seconds to come up. A spinner shows the wait (on a terminal)."""
        out = out or sys.stderr
        deadline = time.monotonic() + limit_s
        with tqdm(
            desc=f"waiting for the API at {self.http.base_url}",
            bar_format="{desc} {elapsed}",
            file=out,
            disable=not out.isatty(),
            leave=False,
        ) as spinner:
            while True:
                try:
                    self.http.get("/healthz", timeout=2.0)
                    return
                except httpx.HTTPError:
                    if time.monotonic() >= deadline:
                        raise ApiError(f"{self._nobody_answers()} (waited {limit_s:.0f} s)") from None
                spinner.refresh()
                time.sleep(0.25)

    def _json(self, response: httpx.Response) -> Any:
        if response.is_success:
            return response.json()
        try:
            problem = response.json()
            message = problem.get("detail") or problem.get("title")
        except ValueError:
            message = response.text[:300]
        raise ApiError(f"{response.request.method} {response.request.url.path}: {response.status_code} {message}")

    def get_json(self, path: str) -> Any:
        return self._json(self._request("GET", path))

    def get_bytes(self, path: str) -> bytes:
        response = self._request("GET", path)
        if not response.is_success:
            self._json(response)
        return response.content

    def submit(self, spec: dict) -> str:
        return self._json(self._request("POST", "/studies", json=spec))["id"]

    def cancel(self, study: str) -> dict:
        return self._json(self._request("POST", f"/studies/{study}/cancel"))

    def validate(self, study: str, spec: dict) -> dict:
        return self._json(self._request("POST", f"/studies/{study}/validate", json=spec))

    def validation(self, study: str, validation: str) -> dict:
        return self._json(self._request("GET", f"/studies/{study}/validations/{validation}"))

    def verify(self, study: str, spec: dict) -> dict:
        return self._json(self._request("POST", f"/studies/{study}/verifications", json=spec))

    def verification(self, study: str, verification: str) -> dict:
        return self._json(self._request("GET", f"/studies/{study}/verifications/{verification}"))

    def study(self, study: str) -> dict:
        return self._json(self._request("GET", f"/studies/{study}"))

    def studies(self) -> list[dict]:
        return self._json(self._request("GET", "/studies"))

    def generations(self, study: str) -> list[dict]:
        return self._json(self._request("GET", f"/studies/{study}/generations"))

    def generation(self, study: str, generation: int) -> dict:
        return self._json(self._request("GET", f"/studies/{study}/generations/{generation}"))


def load_spec(path: Path) -> dict:
    try:
        spec = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ApiError(f"{path}: cannot read the spec ({exc})") from None
    if not isinstance(spec, dict):
        raise ApiError(f"{path}: a study spec is a mapping of fields")
    return spec


def format_objectives(objectives: dict[str, float] | None) -> str:
    if not objectives:
        return "failed"
    return "  ".join(f"{k} {v:.5f}" if k == "eta" else f"{k} {v:g}" for k, v in objectives.items())


def generation_line(summary: dict) -> str:
    fittest = summary["fittest"]
    hv = summary["hypervolume"]
    params = "  ".join(f"{k}={v:.3g}" for k, v in fittest["params"].items()) if fittest else ""
    objective = f" [SF: {summary['current_objective']}]" if summary["current_objective"] else ""
    hv_text = f"hypervolume {hv:.4g}" if hv is not None else "hypervolume -"
    return (
        f"generation {summary['generation']:>3}{objective}: fittest #{fittest['id'] if fittest else '-'} "
        f"{format_objectives(fittest['objectives'] if fittest else None)}  |  {params}  |  {hv_text}"
    )


def watch(client: Client, study: str, poll_s: float = 0.5, out: TextIO | None = None) -> dict:
    """A progress bar for the current generation and a line per finished generation, until the study ends."""
    out = out or sys.stdout
    printed = 0
    bar: tqdm | None = None
    bar_generation = -1
    while True:
        status = client.study(study)
        summaries = client.generations(study) if status["generations_done"] > printed else []
        for summary in summaries[printed:]:
            if bar is not None:
                bar.close()
                bar = None
            print(generation_line(summary), file=out, flush=True)
        printed = max(printed, len(summaries))
        if status["status"] != "running":
            if bar is not None:
                bar.close()
            return status
        progress = status["generation_progress"]
        if status["generation"] != bar_generation or bar is None:
            if bar is not None:
                bar.close()
            bar_generation = status["generation"]
            bar = tqdm(
                total=progress["total"],
                desc=f"generation {bar_generation}",
                unit="eval",
                leave=False,
                file=out,
                dynamic_ncols=True,
                disable=not out.isatty(),
            )
        bar.n = progress["evaluated"]
        bar.set_postfix_str(f"{status['throughput_per_s']:.1f} eval/s, ETA {_eta(status['eta_s'])}")
        bar.refresh()
        time.sleep(poll_s)


def _eta(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    return f"{int(seconds // 60)}m{int(seconds % 60):02d}s"


def print_status(status: dict, out: TextIO | None = None) -> None:
    out = out or sys.stdout
    e = status["evaluations"]
    print(
        f"{status['id']}  {status['name']}  [{status['status']}]  generation {status['generation']} "
        f"({status['generations_done']}/{status['generations']} done)  evaluations {e['done']}/{e['expected']} "
        f"ok, {e['failed']} failed, {e['running']} in flight  {status['throughput_per_s']:.1f} eval/s  "
        f"ETA {_eta(status['eta_s'])}",
        file=out,
    )
    if status.get("reason"):
        print(f"  {status['status']}: {status['reason']}", file=out)


def still_running(study: str, out: TextIO | None = None) -> None:
    """What Ctrl-C in a watch means: the study is the stack's, not this terminal's."""
    out = out or sys.stderr
    print(
        f"\nstopped watching; study {study} goes on running. Watch it again with `mogaslam status {study} --watch`, "
        f"stop it with `mogaslam cancel {study}`.",
        file=out,
    )


def print_generation(record: dict, out: TextIO | None = None, limit: int | None = None) -> None:
    out = out or sys.stdout
    objective = f", SF objective {record['current_objective']}" if record["current_objective"] else ""
    hv = record["hypervolume"]
    hv_text = f"hypervolume {hv:.4g}" if hv is not None else "no hypervolume"
    print(
        f"generation {record['generation']} ({record['ranking']}, score = {record['score_name']}{objective}); "
        f"{hv_text}",
        file=out,
    )
    print(f"{'place':>5} {'id':>5} {'score':>7}  {'front':5} {'kept':4}  parameters  |  objectives", file=out)
    members = record["members"][:limit] if limit else record["members"]
    for m in members:
        params = " ".join(f"{k}={v:.3g}" for k, v in m["params"].items())
        score = f"{m['score']:.4g}" if m["score"] is not None else "-"
        print(
            f"{m['place']:>5} {m['candidate']:>5} {score:>7}  {'*' if m['nondominated'] else '':5} "
            f"{'yes' if m['survived'] else '':4}  {params}  |  {format_objectives(m['objectives'])}",
            file=out,
        )


def print_front(client: Client, study: str, out: TextIO | None = None) -> None:
    out = out or sys.stdout
    status = client.study(study)
    last = status["generations_done"] - 1
    if last < 0:
        print("no generation finished", file=out)
        return
    record = client.generation(study, last)
    by_id = {m["candidate"]: m for m in record["members"]}
    fittest = by_id.get(record["fittest"])
    if fittest:
        params = "  ".join(f"{k} = {v:.4g}" for k, v in fittest["params"].items())
        print(
            f"\nFittest candidate of generation {last}: #{fittest['candidate']}\n  {params}\n"
            f"  {format_objectives(fittest['objectives'])}",
            file=out,
        )
        if fittest.get("ground_truth"):
            gt = fittest["ground_truth"]
            print(
                f"  ground truth: ATE {gt['ate_m'] * 100:.1f} cm, occupied precision {gt['occupied_precision']:.3f},"
                f" {gt['closures_accepted']} loop closures ({gt['closures_wrong']} wrong)",
                file=out,
            )
    print(f"\nPareto front of generation {last} ({len(record['front'])} candidates):", file=out)
    for cid in record["front"]:
        m = by_id[cid]
        params = "  ".join(f"{k}={v:.3g}" for k, v in m["params"].items())
        print(f"  #{cid:<5} {format_objectives(m['objectives'])}  |  {params}", file=out)


def watch_validation(client: Client, study: str, validation: str, poll_s: float = 0.5) -> str:
    """Wait for a validation's runs; its table as Markdown."""
    while client.validation(study, validation)["status"] == "running":
        time.sleep(poll_s)
    return client.get_bytes(f"/studies/{study}/validations/{validation}?format=md").decode()


def watch_verification(
    client: Client, study: str, verification: str, poll_s: float = 0.5, out: TextIO | None = None
) -> dict:
    """Wait for a verification's runs, showing how many are done; the finished verification."""
    out = out or sys.stdout
    shown = -1
    while True:
        current = client.verification(study, verification)
        if current["runs_done"] != shown:
            shown = current["runs_done"]
            line = f"\r  verification {verification}: {shown}/{current['runs_total']} runs"
            print(line, end="", file=out, flush=True)
        if current["status"] != "running":
            print(file=out)
            return current
        time.sleep(poll_s)


def dump(obj: Any) -> str:
    return json.dumps(obj, indent=2)
