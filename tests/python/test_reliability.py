"""Reliability and input handling (issue 16): hostile numbers, locked output folders,
self-contained training folders, plans checked against their spec, atomic plan files, Ctrl-C
keeping the plan, and errors (exit 2, naming the file, key or limit) instead of tracebacks.

Every test here failed on the code before issue 16 and passes after; tests/python/test_fuzz_inputs.py
throws generated hostile inputs at both CLIs."""
from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import mvltl
from mvltl._mvplan import find_mvplan
from mvltl.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

#: A small world: the start, two goals, no obstacle; written as JSON (a JSON document is a valid spec).
SPEC_DATA = dict(dimension=2, bounds=[[0, 4], [0, 4]], robot=dict(radius=0.2), start=[1, 1],
                 regions=dict(a=dict(type="sphere", center=[3, 1], radius=0.4),
                              b=dict(type="sphere", center=[3, 3], radius=0.4)),
                 task="G !o & F a", planner=dict(step=0.5, iterations=400, seed=0))
SPEC = json.dumps(SPEC_DATA, indent=1)

#: Training budget that exercises the bookkeeping in seconds, not a useful policy.
TINY_CONFIG = dict(steps=300, learning_starts=100, eval_every=300, eval_episodes=1, checkpoint_every=300,
                   batch_size=32, net=[16, 16], target_success=None)


def run_cli(*args, timeout=120, **kw) -> subprocess.CompletedProcess:
    """``python -m mvltl ARGS`` in a fresh process (a crash there is a signal, not a dead pytest)."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "mvltl", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, **kw)


def mvplan(*args, timeout=60, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([str(find_mvplan()), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          **kw)


@pytest.fixture()
def spec_file(tmp_path) -> Path:
    f = tmp_path / "world.yaml"
    f.write_text(SPEC)
    return f


def spec_text(**changes) -> str:
    """SPEC with top-level keys replaced (``key=None`` drops the key)."""
    data = json.loads(SPEC)
    for k, v in changes.items():
        if v is None:
            data.pop(k, None)
        else:
            data[k] = v
    return json.dumps(data)


# ----------------------------------------------------------------------------- 1: the SIGSEGV

def test_huge_coordinates_are_a_spec_error_not_a_crash(tmp_path):
    bad = tmp_path / "huge.yaml"
    bad.write_text(spec_text(bounds=[[0, 1e156], [0, 1e156]], start=[1e155, 1e155], regions={}, task="G !o"))
    with pytest.raises(mvltl.SpecError, match=r"huge.yaml: bounds\[0\]\[1\]: magnitude 1e\+156 exceeds the limit"):
        mvltl.load_spec(bad)
    r = mvplan("plan", bad, "--iterations", 50)
    assert r.returncode == 2 and "exceeds the limit 1e+09" in r.stderr, r.stderr
    # The Python API in its own process: before, the interpreter died with SIGSEGV.
    code = f"import mvltl\ntry:\n    mvltl.plan({str(bad)!r}, iterations=50)\nexcept mvltl.SpecError as e:\n    print('SpecError', e)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("SpecError"), (r.returncode, r.stderr)


# ----------------------------------------------------------------------------- 2: one writer per folder

def test_a_second_train_into_a_busy_folder_is_refused_and_the_first_finishes(spec_file, tmp_path):
    first_plan, other_plan = tmp_path / "p0.json", tmp_path / "p1.json"
    mvltl.plan(spec_file, seed=0).save(first_plan)
    mvltl.plan(spec_file, seed=1, iterations=300).save(other_plan)
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps(dict(TINY_CONFIG, steps=600, eval_every=300, checkpoint_every=300)))
    out = tmp_path / "train"
    first = subprocess.Popen([sys.executable, "-m", "mvltl", "train", str(first_plan), str(spec_file), "--robot",
                              "car", "--config", str(cfg), "--out", str(out), "--quiet", "--workers", "1",
                              "--segments", "0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=dict(os.environ, OMP_NUM_THREADS="1"))
    try:
        lock = out / ".mvltl.lock"
        deadline = time.time() + 120
        while time.time() < deadline and first.poll() is None and "mvltl train (pid" not in (
                lock.read_text() if lock.exists() else ""):
            time.sleep(0.05)
        assert first.poll() is None, "the first run ended before the second started"
        r = run_cli("train", other_plan, spec_file, "--robot", "car", "--config", cfg, "--out", out, "--quiet")
        assert r.returncode == 2, r.stderr
        assert f"{out}: another process is writing this folder (mvltl train (pid {first.pid}))" in r.stderr
        assert "Traceback" not in r.stderr
        _, err = first.communicate(timeout=300)
    finally:
        first.kill()
    assert first.returncode == 0, err[-2000:]
    from mvltl.training.manifest import read_manifest

    manifest = read_manifest(out)
    assert (out / "plan.json").read_text() == first_plan.read_text()       # not the second plan
    assert all(e["job"]["plan_json"] == mvltl.Plan.load(first_plan).to_json(None) for e in manifest["jobs"])
    # The lock went with the process: the folder takes a new run (here: one that fails fast).
    from mvltl.locking import folder_lock

    with folder_lock(out, "test"):
        pass


def test_the_folder_lock_is_reentrant_and_names_its_holder(tmp_path):
    from mvltl.locking import FolderLockedError, folder_lock

    code = ("import sys, time\nfrom mvltl.locking import folder_lock\n"
            f"with folder_lock({str(tmp_path)!r}, 'holder'):\n    print('held', flush=True)\n    time.sleep(60)")
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(FolderLockedError, match=rf"another process is writing this folder \(holder \(pid {holder.pid}\)\)"):
            with folder_lock(tmp_path, "me"):
                pass
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    with folder_lock(tmp_path, "outer"), folder_lock(tmp_path / ".", "inner"):   # re-entrant in one process
        pass


# ----------------------------------------------------------------------------- 3: self-contained folders

@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    from mvltl.cli_learning import train_plan
    from mvltl.training.config import TrainConfig

    folder = tmp_path_factory.mktemp("rel")
    (folder / "world.yaml").write_text(SPEC)
    spec = mvltl.load_spec(folder / "world.yaml")
    plan = mvltl.plan(spec, seed=0)
    out = folder / "train"
    manifest = train_plan(plan, spec, "car", "tube", TrainConfig(**TINY_CONFIG), out, workers=2, progress=False)
    assert all(r["status"] == "ok" for r in manifest["results"])
    return out, spec, plan


def test_a_copied_training_folder_runs_its_own_models(trained, tmp_path, capsys):
    from mvltl.chain import ChainedPolicy

    out, _, _ = trained
    text = (out / "train.json").read_text()
    assert str(out.resolve()) not in text        # every path inside the folder is relative to it
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    policy = ChainedPolicy.load(copy)
    assert all(Path(j.out_dir).parent == copy.resolve() for j in policy.jobs)
    (copy / "segment_00" / "model.zip").unlink()
    # Before: the copy loaded the original's model.zip through the absolute out_dir.
    with pytest.raises(FileNotFoundError, match=rf"{copy.resolve()}/segment_00/model.zip: the model"):
        ChainedPolicy.load(copy)
    assert main(["run", str(copy)]) == 2
    assert f"{copy.resolve()}/segment_00/model.zip: the model of segment_00 is missing" in capsys.readouterr().err
    assert ChainedPolicy.load(out).models           # the original is untouched


def test_progress_json_holds_a_number_after_resume(trained, tmp_path):
    from mvltl.training.group import train_group
    from mvltl.training.manifest import read_manifest
    from mvltl.training.tasks import SegmentJob

    out, _, _ = trained
    copy = tmp_path / "again"
    shutil.copytree(out, copy)
    job = SegmentJob(**read_manifest(copy)["jobs"][0]["job"])
    # Resume a finished job: nothing is left to train, progress.json is written from log.csv
    # (before: its success was the CSV text "1.0").
    assert train_group([job], resume=True)[0]["status"] == "ok"   # the trainer that wrote it
    progress = json.loads((Path(job.out_dir) / "progress.json").read_text())
    assert isinstance(progress["success"], float), progress


# ----------------------------------------------------------------------------- 4: plans for another world

def test_a_plan_for_another_world_is_refused_unless_forced(spec_file, tmp_path, capsys):
    plan = mvltl.plan(spec_file, seed=0)
    assert plan.provenance["world"] == mvltl.load_spec(spec_file).fingerprint
    assert plan.provenance["task_from"] == "spec" and plan.provenance["spec"] == str(spec_file)
    plan_file = tmp_path / "plan.json"
    plan.save(plan_file)
    other = tmp_path / "other.yaml"       # another world: an obstacle more
    other.write_text(spec_text(obstacles=[{"type": "box", "min": [1.8, 2], "max": [2.2, 3]}]))
    assert main(["train", str(plan_file), str(other), "--robot", "car", "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err
    assert f"{plan_file} was not made for {other}: its world fingerprint" in err
    assert "--force" in err and not (tmp_path / "t").exists()
    png = tmp_path / "p.png"
    assert main(["plot", str(plan_file), "--spec", str(other), "--out", str(png)]) == 2
    assert "was not made for" in capsys.readouterr().err
    assert main(["plot", str(plan_file), "--spec", str(other), "--out", str(png), "--force"]) == 0 and png.exists()
    # The same world with another task in the file: a stale plan.
    retasked = tmp_path / "retasked.yaml"
    retasked.write_text(spec_text(task="G !o & F b"))
    assert main(["plot", str(plan_file), "--spec", str(retasked), "--out", str(png)]) == 2
    assert "it was planned for the task 'G !o & F a'" in capsys.readouterr().err
    # An explicit --task is the user's: the spec's own task does not have to match.
    assert main(["plan", str(retasked), "--task", "G !o & F a", "--out", str(tmp_path / "t.json"), "--quiet"]) == 0
    assert main(["plot", str(tmp_path / "t.json"), "--spec", str(retasked), "--out", str(png)]) == 0


def test_a_plan_without_provenance_is_checked_by_its_content(spec_file, tmp_path):
    """The issue's cases: an AP the spec lacks, a waypoint at (100, 100), another start."""
    from mvltl.planning import PlanMismatchError, check_plan_matches

    spec = mvltl.load_spec(spec_file)
    data = json.loads(mvltl.plan(spec, seed=0).to_json())
    del data["provenance"]                            # as plans written before issue 16

    def check(d):
        check_plan_matches(mvltl.Plan.from_json(json.dumps(d)), spec, plan_name="old.json")

    check(data)
    bad = json.loads(json.dumps(data))
    bad["aps"] = bad["aps"] + ["zz"]
    with pytest.raises(PlanMismatchError, match=r"old.json was not made for .*world.yaml: its APs zz are not defined"):
        check(bad)
    bad = json.loads(json.dumps(data))
    bad["segments"][0]["waypoints"][-1] = [100.0, 100.0]
    with pytest.raises(PlanMismatchError, match=r"segments\[0\] point \[100.0, 100.0\] is outside the bounds"):
        check(bad)
    bad = json.loads(json.dumps(data))
    bad["prefix"][0]["x"] = [2.0, 2.0]
    with pytest.raises(PlanMismatchError, match=r"it starts at \[2.0, 2.0\], the spec's start is \[1.0, 1.0\]"):
        check(bad)


def test_train_records_a_forced_plan_and_run_checks_the_folder(trained, tmp_path):
    from mvltl.chain import ChainedPolicy
    from mvltl.planning import PlanMismatchError

    out, _, _ = trained
    copy = tmp_path / "tampered"
    shutil.copytree(out, copy)
    manifest = json.loads((copy / "train.json").read_text())
    assert len(manifest["specs"]) == 1               # written once, the jobs refer to it
    s = json.loads(manifest["specs"][0])             # a train.json edited to another world
    s["start"] = [1.5, 1.0]
    manifest["specs"][0] = json.dumps(s)
    (copy / "train.json").write_text(json.dumps(manifest))
    with pytest.raises(PlanMismatchError, match="its world fingerprint"):
        ChainedPolicy.load(copy)
    manifest["plan_check_skipped"] = True            # what train --force records
    (copy / "train.json").write_text(json.dumps(manifest))
    assert ChainedPolicy.load(copy).models


# ----------------------------------------------------------------------------- 5: size budget, sparse planner

def ring_hoa(n: int, path: Path) -> Path:
    """A state-based n-state automaton over the spec's APs a, b, o: a ring whose step q -> q+1
    needs a or b, a jump q -> 3q+1, self-loops on !o; every 10th state accepting."""
    with path.open("w") as f:
        f.write(f'HOA: v1\nname: "ring {n}"\nStates: {n}\nStart: 0\nAP: 3 "a" "b" "o"\nacc-name: Buchi\n'
                "Acceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels state-acc\n--BODY--\n")
        for q in range(n):
            f.write(f"State: {q}{' {0}' if q % 10 == 9 else ''}\n[!2] {q}\n[{q % 2}&!2] {(q + 1) % n}\n"
                    f"[{(q + 1) % 2}&!2] {(3 * q + 1) % n}\n")
        f.write("--END--\n")
    return path


def test_an_automaton_above_max_automaton_states_is_a_clear_error(spec_file, tmp_path, capsys):
    """200,000 states (before: std::bad_alloc, exit 1 / a MemoryError traceback): exit 2 in both
    CLIs and PlannerLimitError in Python, naming the limit and the size; the key sets it."""
    hoa = ring_hoa(200_000, tmp_path / "huge.hoa")
    r = mvplan("plan", spec_file, "--nba", hoa, "--quiet", timeout=120)
    assert r.returncode == 2, (r.returncode, r.stderr[-500:])
    assert "200000 states" in r.stderr and "max_automaton_states = 20000" in r.stderr, r.stderr
    assert main(["plan", str(spec_file), "--nba", str(hoa), "--out", str(tmp_path / "p.json")]) == 2
    err = capsys.readouterr().err
    assert "max_automaton_states = 20000" in err and "Traceback" not in err, err
    small = ring_hoa(300, tmp_path / "small.hoa")
    spec = mvltl.parse_spec(spec_text(planner=dict(step=0.5, iterations=50, max_automaton_states=100)), "w.yaml")
    with pytest.raises(mvltl.PlannerLimitError) as e:
        mvltl.plan(spec, nba=small.read_text())
    assert isinstance(e.value, ValueError)
    assert (e.value.limit, e.value.size, e.value.bound) == ("max_automaton_states", 300, 100)
    assert "300 states" in str(e.value)
    spec = mvltl.parse_spec(spec_text(planner=dict(step=0.5, iterations=50, max_automaton_states=0)), "w.yaml")
    assert mvltl.plan(spec, nba=small.read_text()).found is not None  # 0: no limit
    with pytest.raises(mvltl.SpecError, match="max_automaton_states"):
        mvltl.parse_spec(spec_text(planner=dict(max_automaton_states=-1)), "w.yaml")


def test_a_large_automaton_plans_in_little_memory(spec_file, tmp_path):
    """4,000 states, 300 iterations under a 512 MB address-space limit. Before issue 16 every
    tree position held a 4,000 x 4,000 table (16 MB): this run needed gigabytes."""
    hoa = ring_hoa(4000, tmp_path / "big.hoa")
    out = tmp_path / "plan.json"

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (512 << 20, 512 << 20))

    r = mvplan("plan", spec_file, "--nba", hoa, "--iterations", 300, "--no-certify", "--quiet", "--out", out,
               preexec_fn=limit, timeout=300)
    assert r.returncode in (0, 3, 4), (r.returncode, r.stderr[-500:])
    stats = json.loads(out.read_text())["stats"]
    assert stats["prefix_iterations"] >= 300, stats


# ----------------------------------------------------------------------------- 6: atomic mvplan --out

def test_mvplan_out_is_replaced_atomically(spec_file, tmp_path):
    out = tmp_path / "plan.json"
    assert mvplan("plan", spec_file, "--out", out, "--quiet").returncode == 0
    before = out.read_bytes()
    assert len(before) > 2048

    def small_file_limit():          # a write of the plan fails half-way (like a full disk)
        resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))

    r = mvplan("plan", spec_file, "--out", out, "--seed", 5, "--quiet", preexec_fn=small_file_limit)
    assert r.returncode == 2, (r.returncode, r.stderr)      # before: killed by SIGXFSZ, the file cut to 2 KiB
    assert "cannot write the plan (File too large); the previous file, if any, is unchanged" in r.stderr
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".plan.json")] == []   # no temporary left


def test_out_to_a_device_a_fifo_or_a_symlink_in_both_clis(spec_file, tmp_path):
    """--out naming a device or FIFO is refused (a rename over /dev/null would replace the
    device itself); a symlink's target is written and the link stays; both CLIs; files get the
    mode a plain open gives."""
    import os

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for bad in (fifo, "/dev/null"):
        r = mvplan("plan", spec_file, "--out", bad, "--quiet")
        assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr
        r = subprocess.run([sys.executable, "-m", "mvltl", "plan", str(spec_file), "--out", str(bad)],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr
    assert Path("/dev/null").is_char_device()
    target = tmp_path / "real.json"
    target.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    assert mvplan("plan", spec_file, "--out", link, "--quiet").returncode == 0
    assert link.is_symlink() and len(target.read_text()) > 100
    mask = os.umask(0o022)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


# ----------------------------------------------------------------------------- 7: Ctrl-C keeps the plan

def _wait_for_core(proc: subprocess.Popen, timeout: float = 60) -> None:
    """Until the process has mapped mvltl's C++ module (it is past its imports), plus a margin."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        try:
            if "_core" in Path(f"/proc/{proc.pid}/maps").read_text():
                time.sleep(1.5)
                return
        except OSError:
            pass
        time.sleep(0.05)


def test_ctrl_c_on_mvltl_plan_writes_the_best_plan(spec_file, tmp_path):
    out = tmp_path / "plan.json"
    proc = subprocess.Popen([sys.executable, "-m", "mvltl", "plan", str(spec_file), "--iterations", "1000000000",
                             "--time-limit", "120", "--out", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_core(proc)
        assert proc.poll() is None
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, stderr          # before: 130 and no file
    assert "mvltl: interrupted; wrote the best plan found so far" in stderr
    plan = mvltl.Plan.load(out)
    assert plan.found and 0 < plan.stats["iterations"] < 1_000_000_000
    assert "plan found" in stdout


# ----------------------------------------------------------------------------- 8: no tracebacks

@pytest.mark.parametrize("args, message", [
    (["--seed", "-1"], "argument --seed: '-1': expected a seed in [0, 18446744073709551615]"),
    (["--seed", str(2**64)], "expected a seed in [0, 18446744073709551615]"),
    (["--iterations", str(2**63)], "argument --iterations: '9223372036854775808': expected a number of iterations"),
    (["--iterations", "0"], "expected a number of iterations in [1,"),
    (["--time-limit", "0"], "argument --time-limit: '0': expected a number of seconds in (0,"),
    (["--beta", "0"], "argument --beta: '0': expected a weight (inf: violation first) in (0, inf]"),
    (["--step", "1e300"], "argument --step: '1e300': expected a length in metres in (0, 1e+09]"),
])
def test_mvltl_plan_option_errors_exit_2(spec_file, capsys, args, message):
    """Checked where the option is parsed (mvltl.options.LIMITS), with the option's name."""
    with pytest.raises(SystemExit) as e:
        main(["plan", str(spec_file), "--quiet", *args])
    assert e.value.code == 2
    assert message in capsys.readouterr().err


def test_mvplan_and_mvltl_agree_on_time_limit_0_and_beta_0(spec_file):
    for option in (["--time-limit", "0"], ["--beta", "0"]):
        r = mvplan("plan", spec_file, *option)
        assert r.returncode == 2 and "expected a " in r.stderr and "> 0" in r.stderr, r.stderr
        assert run_cli("plan", spec_file, *option).returncode == 2
    # beta: 0 in the file is documented as an error (docs/spec_format.md: beta > 0)
    with pytest.raises(mvltl.SpecError, match="planner.beta: must be positive"):
        mvltl.parse_spec(spec_text(planner={"beta": 0}), "b.yaml")


def test_plot_and_train_given_a_json_list_as_plan(spec_file, tmp_path, capsys):
    bad = tmp_path / "list.json"
    bad.write_text("[1, 2]")
    assert main(["plot", str(bad), "--spec", str(spec_file)]) == 2
    assert f"{bad}: not a plan: expected a JSON object (docs/formats.md), got a list" in capsys.readouterr().err
    assert main(["train", str(bad), str(spec_file), "--robot", "car", "--out", str(tmp_path / "t")]) == 2
    assert "not a plan" in capsys.readouterr().err


def test_truncated_plan_json_names_the_file(spec_file, tmp_path, capsys):
    f = tmp_path / "cut.json"
    text = mvltl.plan(spec_file).to_json()
    f.write_text(text[: len(text) // 2])
    assert main(["plot", str(f), "--spec", str(spec_file)]) == 2
    assert f"{f}: not a plan: invalid JSON at line" in capsys.readouterr().err


def test_out_of_memory_is_exit_2_with_a_message(spec_file, tmp_path):
    """A 400,000-state automaton (11 MB of HOA) under an address-space limit that the small spec
    plans within: std::bad_alloc in mvplan, MemoryError in Python; both exit 2 naming the
    problem (before: exit 1 with a bare std::bad_alloc, and a Python traceback). The size
    budget is lifted (max_automaton_states: 0) so that memory, not the budget, ends it."""
    n = 400_000
    unlimited = tmp_path / "unlimited.yaml"
    unlimited.write_text(spec_text(planner=dict(SPEC_DATA["planner"], max_automaton_states=0)))
    hoa = tmp_path / "huge.hoa"
    with hoa.open("w") as f:
        f.write(f'HOA: v1\nStates: {n}\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n'
                "properties: trans-labels explicit-labels state-acc\n--BODY--\n")
        for q in range(n):
            f.write(f"State: {q} {{0}}\n[0] {(q + 1) % n}\n")
        f.write("--END--\n")
    for run, megabytes, message in [(mvplan, 64, "out of memory (std::bad_alloc) in 'mvplan plan'"),
                                    (run_cli, 176, "out of memory in 'mvltl plan'")]:
        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (megabytes << 20, megabytes << 20))

        r = run(*["plan", spec_file, "--iterations", 100, "--quiet"], preexec_fn=limit, timeout=180)
        assert r.returncode == 0, ("the small spec must plan under the limit", r.stderr[-500:])
        r = run(*["plan", unlimited, "--nba", hoa, "--iterations", 100, "--quiet"], preexec_fn=limit, timeout=180)
        assert r.returncode == 2, (r.returncode, r.stderr[-500:])
        assert message in r.stderr and "Traceback" not in r.stderr, r.stderr[-500:]


def test_the_mvplan_shim_is_quick_to_reach_the_binary(monkeypatch):
    """Ctrl-C in the shim's first moments: ``import mvltl`` no longer loads numpy (a second or
    more on a loaded machine, when a Ctrl-C gave a traceback), and a KeyboardInterrupt before
    the exec exits 130 quietly."""
    code = "import sys, mvltl._mvplan; print(sorted(m for m in ('numpy', 'mvltl.planning', 'mvltl._core') if m in sys.modules))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr
    from mvltl import _mvplan

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(_mvplan, "find_mvplan", interrupted)
    with pytest.raises(SystemExit) as exit_info:
        _mvplan.main()
    assert exit_info.value.code == 130


# ----------------------------------------------------------------------------- 9: clear messages

def test_non_utf8_spec_is_a_spec_error_naming_file_and_line(tmp_path, capsys):
    f = tmp_path / "latin1.yaml"
    f.write_bytes(SPEC.replace('"task": "G !o & F a"', '"task": "G !o & F a caf\xe9"').encode("latin-1"))
    line = SPEC.splitlines().index(' "task": "G !o & F a",') + 1
    with pytest.raises(mvltl.SpecError, match=rf"latin1.yaml: not UTF-8 text: invalid byte 0xE9 .*\(line {line}, column 25\)"):
        mvltl.load_spec(f)
    assert main(["plan", str(f)]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err
    r = mvplan("plan", f)
    assert r.returncode == 2 and "latin1.yaml: not UTF-8 text: invalid byte 0xE9" in r.stderr


def test_python_formula_errors_name_the_file_and_the_task_key(tmp_path, capsys):
    f = tmp_path / "t.yaml"
    f.write_text(spec_text(task="G !o & F (a &"))
    with pytest.raises(mvltl.LtlSyntaxError, match=r"t.yaml: task: malformed formula at column \d+"):
        mvltl.plan(f)
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"mvltl: error: {f}: task: malformed formula at column" in err and "^" in err
    r = mvplan("plan", f)
    assert r.returncode == 2 and f"{f}: task: malformed formula at column" in r.stderr


def test_unicode_operators_get_a_hint(spec_file, capsys):
    assert main(["plan", str(spec_file), "--task", "G \u00ac o \u2227 F a"]) == 2
    assert "write ! for \u00ac" in capsys.readouterr().err
    r = mvplan("plan", spec_file, "--task", "G !o \u2227 F a")
    assert r.returncode == 2 and "write & for \u2227" in r.stderr, r.stderr
    r = mvplan("ltl2nba", "\u25a1 a")
    assert r.returncode == 2 and "write G for \u25a1" in r.stderr, r.stderr
    assert main(["translate", "\u25a1 a"]) == 2
    assert "malformed formula at column 1: " in (err := capsys.readouterr().err) and "write G for \u25a1" in err


@pytest.mark.parametrize("what, content, message", [
    ("a directory", None, "is a directory, not a file"),
    ("a bow-tie polygon", spec_text(obstacles=[{"type": "polygon", "vertices": [[2, 2], [3, 3], [3, 2], [2, 3]]}]),
     "obstacles[0].vertices: edges 0 and 2 cross (a self-intersecting polygon"),
    ("deep YAML", "dimension: 2\nbounds: " + "[" * 5000 + "]" * 5000 + "\n",
     "lists and mappings nested 5000 deep exceed the limit of 64 levels"),
    ("bounds of 1.7e308", spec_text(bounds=[[-1.7e308, 1.7e308], [0, 4]]),
     "bounds[0][0]: magnitude -1.7e+308 exceeds the limit 1e+09 of numbers in a spec"),
])
def test_spec_messages_name_the_file_and_key(tmp_path, capsys, what, content, message):
    f = tmp_path / "case.yaml"
    if content is None:
        f.mkdir()
    else:
        f.write_text(content)
    assert main(["plan", str(f)]) == 2, what
    assert f"{f}: {message}" in capsys.readouterr().err, what
    r = mvplan("plan", f)
    assert r.returncode == 2 and f"{f}: {message}" in r.stderr, (what, r.stderr)


def test_dev_zero_as_input_ends_quickly_with_the_size_limit(spec_file):
    t0 = time.monotonic()
    r = mvplan("plan", "/dev/zero", timeout=30)
    assert r.returncode == 2 and "/dev/zero: larger than the limit of 16 MiB of an input file" in r.stderr
    r = mvplan("plan", spec_file, "--nba", "/dev/zero", timeout=30)
    assert r.returncode == 2 and "/dev/zero: larger than the limit" in r.stderr
    r = run_cli("plan", spec_file, "--nba", "/dev/zero", timeout=30)
    assert r.returncode == 2 and "/dev/zero: larger than the limit" in r.stderr
    r = run_cli("plot", "/dev/zero", "--spec", spec_file, timeout=30)
    assert r.returncode == 2 and "/dev/zero: larger than the limit" in r.stderr
    assert time.monotonic() - t0 < 30


# ----------------------------------------------------------------------------- numeric options: one table

@pytest.mark.parametrize("argv, option", [
    (["train", "p.json", "s.yaml", "--robot", "car", "--laps", "-3"], "--laps"),
    (["train", "p.json", "s.yaml", "--robot", "car", "--seed", "-1"], "--seed"),
    (["train", "p.json", "s.yaml", "--robot", "car", "--seed", "1e20"], "--seed"),
    (["eval", "dir", "--episodes", "-3"], "--episodes"),
    (["eval", "dir", "--episodes", "1000000000"], "--episodes"),
    (["run", "dir", "--seed", "-1"], "--seed"),
    (["finetune", "dir", "--out", "x", "--seed", "-1"], "--seed"),
    (["demo", "--episodes", "-2"], "--episodes"),
    (["demo", "--finetune-rounds", "-1"], "--finetune-rounds"),
    (["experiment", "learning-curves", "--steps", "-100"], "--steps"),
    (["experiment", "learning-curves", "--seeds", "-2"], "--seeds"),
    (["experiment", "learning-curves", "--workers", "0"], "--workers"),
    (["experiment", "learning-curves", "--rate", "inf"], "--rate"),
    (["experiment", "infeasibility", "--seal-probability", "2"], "--seal-probability"),
    (["experiment", "infeasibility", "--time-limit", "-1"], "--time-limit"),
    (["experiment", "infeasibility", "--trials", "-1"], "--trials"),
    (["experiment", "infeasibility", "--goals", "0"], "--goals"),
    (["translate", "a", "--max-states", "-1"], "--max-states"),
    (["translate", "a", "--time-limit", "nan"], "--time-limit"),
    (["plan", "s.yaml", "--iterations", "1e10"], "--iterations"),
    (["plan", "s.yaml", "--clearance", "-0.1"], "--clearance"),
])
def test_numeric_options_out_of_range_end_at_once_naming_the_option(argv, option, capsys):
    """Meaningless values a hostile-input probe tried: exit 2 when parsed, naming the option and its
    range, before any file is read or any run starts (mvltl.options.LIMITS)."""
    from mvltl.cli import main

    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and "expected" in err, err


def test_empty_segment_list_is_an_error(spec_file, tmp_path, capsys):
    """``--segments ''`` trained every segment; it is an error naming the option."""
    from mvltl.cli import main

    plan = tmp_path / "p.json"
    assert main(["plan", str(spec_file), "--out", str(plan), "--quiet"]) == 0
    assert main(["train", str(plan), str(spec_file), "--robot", "car", "--segments", "", "--out",
                 str(tmp_path / "t"), "--quiet"]) == 2
    assert "--segments" in capsys.readouterr().err and not (tmp_path / "t" / "train.json").exists()


def test_a_fifo_or_a_nul_in_a_path_is_an_error_not_a_hang(spec_file, tmp_path):
    """A FIFO as the spec, --nba, plan or --config blocked every command that read it, waiting
    for a writer; a path with an embedded NUL loaded the file named by its prefix."""
    import os

    import mvltl
    from mvltl.training.config import load_config

    fifo = tmp_path / "input"
    os.mkfifo(fifo)
    plan = tmp_path / "p.json"
    assert mvplan("plan", spec_file, "--out", plan, "--quiet").returncode == 0
    commands = [["mvplan", "plan", fifo], ["mvplan", "plan", spec_file, "--nba", fifo],
                ["mvltl", "plan", fifo], ["mvltl", "plan", spec_file, "--nba", fifo],
                ["mvltl", "train", fifo, spec_file, "--robot", "car", "--out", tmp_path / "t1"],
                ["mvltl", "train", plan, spec_file, "--robot", "car", "--config", fifo, "--out", tmp_path / "t2"]]
    for cmd in commands:
        r = mvplan(*cmd[1:]) if cmd[0] == "mvplan" else run_cli(*cmd[1:])
        assert r.returncode == 2 and "FIFO" in r.stderr, (cmd, r.returncode, r.stderr[-500:])
    with pytest.raises(mvltl.SpecError, match="NUL"):
        mvltl.load_spec(str(spec_file) + "\0junk")
    with pytest.raises(mvltl.SpecError, match="FIFO"):
        load_config(fifo)


def test_resume_refuses_another_plan(trained, tmp_path):
    """``mvltl train OTHER_PLAN SPEC --resume --out FOLDER`` resumed FOLDER's models for another
    plan and rewrote its plan.json; now it is refused and the folder is left as it was."""
    out, spec, plan = trained
    copy = tmp_path / "train"
    shutil.copytree(out, copy)
    before = (copy / "plan.json").read_bytes()
    other = tmp_path / "other.json"
    mvltl.plan(spec, seed=7, task="G !o & F b").save(other)
    spec_path = tmp_path / "world.yaml"
    spec_path.write_text(SPEC)
    r = run_cli("train", other, spec_path, "--robot", "car", "--resume", "--out", copy, "--quiet")
    assert r.returncode == 2 and "another plan" in r.stderr, r.stderr[-800:]
    assert (copy / "plan.json").read_bytes() == before


@pytest.mark.parametrize("damage, message", [
    (lambda d: d["segments"][0]["waypoints"][1].__setitem__(0, float("nan")), "waypoints must be finite"),
    (lambda d: d["segments"][0]["waypoints"].append(d["segments"][0]["waypoints"][-1]), "cost_to_go has"),
    (lambda d: d["segments"].extend(d["segments"] * 3), "has index"),
    (lambda d: d["prefix"][0].__setitem__("x", [float("inf"), 0.0]), "prefix[0].x"),
])
def test_a_damaged_plan_is_refused_by_every_reader(spec_file, tmp_path, damage, message):
    """NaN waypoints (plot drew them), a waypoint without its cost-to-go (an IndexError when
    training split the segment), segments repeated (trained into the same folders): one check
    where a plan is read, for every command."""
    plan_file = tmp_path / "p.json"
    assert mvplan("plan", spec_file, "--out", plan_file, "--quiet").returncode == 0
    data = json.loads(plan_file.read_text())
    damage(data)
    plan_file.write_text(json.dumps(data))
    for cmd in (["plot", plan_file, "--spec", spec_file, "--out", tmp_path / "p.png"],
                ["train", plan_file, spec_file, "--robot", "car", "--out", tmp_path / "t"]):
        r = run_cli(*cmd)
        assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, (cmd, r.stderr[-600:])


def test_a_robot_for_another_dimension_fails_before_training(trained, tmp_path):
    """``train --robot drone`` on a 2D spec failed in every job after training started."""
    out, _, _ = trained
    spec_path = tmp_path / "world.yaml"
    spec_path.write_text(SPEC)
    r = run_cli("train", out / "plan.json", spec_path, "--robot", "drone", "--out", tmp_path / "t", "--quiet")
    assert r.returncode == 2 and "the drone needs a 3D spec" in r.stderr and "--robot car" in r.stderr, r.stderr
    assert not (tmp_path / "t" / "plan.json").exists()


# ----------------------------------------------------------------------------- issue 27: translation limits

XOR_13 = " xor ".join(f"a{i}" for i in range(13))   # guards of 4096 cubes: ran 82 s under --time-limit 3


def test_ctrl_c_stops_a_translation_at_once(tmp_path):
    """Before: mvltl.translate and mvltl plan ignored Ctrl-C while translating (> 20 s)."""
    script = tmp_path / "interrupt.py"
    script.write_text(
        "import os, signal, threading, time, mvltl\n"
        "threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
        "t0 = time.monotonic()\n"
        "try:\n"
        f"    mvltl.translate({XOR_13!r})\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print(f'interrupted after {time.monotonic() - t0:.2f} s')\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert r.stdout.startswith("interrupted after"), r.stdout + r.stderr
    assert float(r.stdout.split()[2]) < 3.0


def test_ctrl_c_on_mvltl_plan_while_translating_exits_130(tmp_path):
    spec = tmp_path / "w.json"
    spec.write_text(spec_text(regions={f"a{i}": dict(type="sphere", center=[0.3 + 0.25 * i, 3.5], radius=0.1)
                                       for i in range(13)}, task=XOR_13))
    proc = subprocess.Popen([sys.executable, "-m", "mvltl", "plan", str(spec), "--out", str(tmp_path / "p.json"),
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_core(proc)
        assert proc.poll() is None
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
        waited = time.monotonic() - t0
    finally:
        proc.kill()
    assert proc.returncode == 130 and "mvltl: interrupted" in stderr, stderr
    assert waited < 3.0
    assert not (tmp_path / "p.json").exists()


def test_the_planners_time_limit_bounds_the_translation(tmp_path, capsys):
    spec = tmp_path / "w.json"
    spec.write_text(spec_text(regions={f"a{i}": dict(type="sphere", center=[0.3 + 0.25 * i, 3.5], radius=0.1)
                                       for i in range(13)}, task=XOR_13))
    t0 = time.monotonic()
    assert main(["plan", str(spec), "--time-limit", "1", "--out", str(tmp_path / "p.json"), "--quiet"]) == 2
    assert time.monotonic() - t0 < 2.0
    err = capsys.readouterr().err
    assert "translation stopped: time_limit = 1 s" in err and "planner's time limit" in err, err


def test_the_certificate_stops_at_the_planners_time_limit(tmp_path):
    """Before: 20 000 small spheres with --time-limit 1 planned for 24 s (78 s before the
    labeller's and the collision checker's index), the certificate's decompositions ignoring
    the limit. Now the planner stops within the limit's double, with a certificate or saying
    that the time limit stopped it."""
    import random

    rng = random.Random(1)
    obstacles = []
    while len(obstacles) < 20000:
        x, y = rng.uniform(0, 100), rng.uniform(0, 100)
        if (x - 5) ** 2 + (y - 5) ** 2 > 4 and (x - 95) ** 2 + (y - 95) ** 2 > 4:
            obstacles.append(dict(type="sphere", center=[x, y], radius=0.1))
    spec = tmp_path / "many.json"
    spec.write_text(json.dumps(dict(SPEC_DATA, bounds=[[0, 100], [0, 100]], start=[5, 5], obstacles=obstacles,
                                    regions=dict(g=dict(type="sphere", center=[95, 95], radius=1)),
                                    task="G !o & F g", planner=dict(step=1.0, iterations=10**6, seed=0))))
    r = run_cli("plan", spec, "--time-limit", "1", "--out", tmp_path / "p.json", "--quiet", timeout=60)
    assert r.returncode in (0, 3, 4), r.stderr
    plan = json.loads((tmp_path / "p.json").read_text())      # written with or without a plan
    assert plan["stats"]["time_s"] < 2.0
    certificate = plan["certificate"]
    assert certificate["computed"] or certificate["stopped"]      # a bound, or the word that time ran out
    if r.returncode == 3:
        assert "the time limit ended" in r.stderr
