"""Throughput benchmarks (SPEC §6): figures with the machine they ran on, never timed tests.

``run(quick)`` measures, as medians over repeats:

a. scripted trials per second per core for each hand (SSG with ``OS``, SoftHand with ``2B``,
   object ``cracker_box``), one process;
b. env step overhead, as a ratio, two ways: the same scene stepped through ``env.step`` with the
   hand holding still against a raw ``stepSimulation()`` loop of as many physics steps, each after
   the fingers' spring update (no contacts: the cheapest physics, so the largest share of Python);
   and one scripted grasp
   through ``env.step`` against a raw replay of the same wrist and finger commands (contacts, the
   physics of a real trial);
c. pool scaling: the same trial list through ``run_specs`` on 2 workers against 1 worker, as a
   speed-up ratio (pool start-up included, as a user pays it), beside the machine's own scaling
   of a CPU-bound loop on 2 processes. MuJoCo's trials are short enough that the pool's start-up is a
   large part of the same list's time, so MuJoCo is also measured on a list :data:`MUJOCO_POOL_FACTOR`
   times longer: about PyBullet's serial seconds.

d. scripted trials on the ten ``training`` objects (the objects the control track trains on) per second per
   core, and a trial's whole time, reset included, over the raw physics steps of the same trials.

``scoop-gym bench [--quick] [--out FILE.json]`` and ``scripts/bench.py`` call it.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable
from importlib import metadata

from scoop_gym.provenance import describe, result_stamp

BENCH_OBJECT = "cracker_box"

MUJOCO_POOL_FACTOR = 4
"""(c) MuJoCo's longer trial list, in multiples of the common one: MuJoCo's scripted SSG trial takes about a
quarter of PyBullet's time."""

BENCH_SCOOPS = {"ssg": "OS", "softhand": "2B"}
"""Hand -> scoop measured in (a): each hand's reference scoop (SPEC §2 table)."""


def cpu_info() -> tuple[str, str | None]:
    """The CPU's model name and its microarchitecture as ``"family F, model M"`` (None off Linux).

    The name alone can hide the microarchitecture: two machines here both report "AMD EPYC" and round the
    same rollouts differently (family 25, model 17 has AVX-512, which can change the vector kernels numpy
    dispatches to). Fingerprints therefore compare the family and model too.
    """
    cpu, fields = platform.processor() or platform.machine(), {}
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key = key.strip().lower()
                if key in ("model name", "cpu family", "model") and key not in fields:
                    fields[key] = value.strip()
                if not line.strip():
                    break  # the first processor's block is enough
    except OSError:
        pass
    cpu = fields.get("model name", cpu)
    arch = f"family {fields['cpu family']}, model {fields['model']}" if {"cpu family", "model"} <= set(fields) \
        else None
    return cpu, arch


def machine_info() -> dict:
    """CPU model (name and microarchitecture), usable cores, Python, PyBullet and MuJoCo versions."""
    cpu, arch = cpu_info()
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1

    def version(dist: str) -> str | None:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return None

    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    # The 1-minute load average before the run: other busy processes skew every figure.
    return {"cpu": cpu, "cpu_arch": arch, "cores": cores, "python": platform.python_version(),
            "pybullet": version("pybullet"), "mujoco": version("mujoco"),
            "numpy": version("numpy"), "platform": platform.platform(), "load_average": load}


def _median_time(fn: Callable[[], object], repeats: int) -> tuple[float, list[float]]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def _specs(hand: str, scoop: str, n: int, seed: int = 0, solver=None, engine: str = "pybullet") -> list:
    from scoop_gym.design import resolve_scoop
    from scoop_gym.objects import resolve_objects
    from scoop_gym.trials import TrialSpec

    obj = resolve_objects(BENCH_OBJECT)[0]
    design = resolve_scoop(hand, scoop)
    return [TrialSpec(hand, scoop, design, obj, seed + k, None, None, solver=solver, engine=engine) for k in range(n)]


def bench_trials(hand: str, scoop: str, n: int, repeats: int, solver=None, engine: str = "pybullet") -> dict:
    """(a) Scripted trials per second on one core."""
    from scoop_gym.trials import run_specs

    specs = _specs(hand, scoop, n, solver=solver, engine=engine)
    run_specs(specs[:1], workers=1)  # warm-up: builds this process's env
    outcomes: list = []

    def once():
        outcomes[:] = run_specs(specs, workers=1)

    median, times = _median_time(once, repeats)
    steps = sum(o.steps for o in outcomes)
    return {"engine": engine, "hand": hand, "scoop": scoop, "object": BENCH_OBJECT, "trials": n, "repeats": repeats,
            "seconds": median, "trials_per_s_per_core": n / median, "ms_per_trial": 1e3 * median / n,
            "control_steps_per_trial": steps / n, "successes": sum(o.success for o in outcomes),
            "all_seconds": times}


def bench_training_trials(hand: str, scoop: str, per_object: int, repeats: int, solver=None,
                          engine: str = "pybullet") -> dict:
    """Scripted trials on the ``training`` objects on one core, and their time over their raw physics.

    ``per_object`` seeds per object (object and wall angle drawn by the env from each seed), run in this process;
    the first trial builds the env and is not timed. ``physics_ratio`` is a trial's whole time (reset, scene
    build, controller and env included) over the raw physics steps of the same trials, timed in a pass of their
    own (:func:`scoop_gym.sim.timed_physics`, whose wrapper would slow the timed trials) after each timed pass,
    so that both medians see the same load: issue 24's target is 1.33 on MuJoCo.
    """
    from scoop_gym.design import resolve_scoop
    from scoop_gym.objects import resolve_objects
    from scoop_gym.sim import timed_physics
    from scoop_gym.trials import TrialSpec, run_specs

    design = resolve_scoop(hand, scoop)
    objects = resolve_objects("training")
    specs = [TrialSpec(hand, scoop, design, obj, k, None, None, solver=solver, engine=engine)
             for k in range(per_object) for obj in objects]
    run_specs(specs[:1], workers=1)  # warm-up: builds this process's env
    outcomes: list = []
    times, physics_times = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        outcomes[:] = run_specs(specs, workers=1)
        times.append(time.perf_counter() - t0)
        physics = [0.0]
        with timed_physics(engine, physics):
            run_specs(specs, workers=1)
        physics_times.append(physics[0])
    median, physics_median = statistics.median(times), statistics.median(physics_times)
    steps = sum(o.steps for o in outcomes)
    return {"engine": engine, "hand": hand, "scoop": scoop, "objects": "training", "trials": len(specs),
            "repeats": repeats, "seconds": median, "trials_per_s_per_core": len(specs) / median,
            "ms_per_trial": 1e3 * median / len(specs), "control_steps_per_trial": steps / len(specs),
            "successes": sum(o.success for o in outcomes), "physics_seconds": physics_median,
            "physics_ratio": median / physics_median, "all_seconds": times, "all_physics_seconds": physics_times}


def bench_env_overhead(hand: str, scoop: str, control_steps: int, repeats: int, solver=None,
                       engine: str = "pybullet") -> dict:
    """(b) ``env.step`` with the hand holding still vs raw stepping of the same scene (``stepSimulation`` or
    ``mj_step``)."""
    import numpy as np

    from scoop_gym.control.action import encode_action
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    env = ScoopGraspEnv(hand=hand, scoop=scoop, object=BENCH_OBJECT, wall_angle=0.0, randomize=False, solver=solver,
                        max_episode_steps=control_steps + 1, engine=engine)
    hold = encode_action(np.zeros(3), 0.0)  # no wrist motion, fingers open
    substeps = env.world.settings.substeps
    try:
        def stepped():
            env.reset(seed=0)
            t0 = time.perf_counter()
            for _ in range(control_steps):
                env.step(hold)
            return time.perf_counter() - t0

        def raw():
            env.reset(seed=0)
            # The finger joints' springs are part of the physics (physics version 3): their torques are set
            # before every physics step, in the raw loop as in the env.
            step, drive = env.world.physics_step, env.hand.drive_step
            t0 = time.perf_counter()
            for _ in range(control_steps * substeps):
                drive()
                step()
            return time.perf_counter() - t0

        stepped()  # warm-up
        # Interleaved, so that a slow spell of the machine falls on both sides alike.
        env_times, raw_times = zip(*[(stepped(), raw()) for _ in range(repeats)], strict=True)
    finally:
        env.close()
    t_env, t_raw = statistics.median(env_times), statistics.median(raw_times)
    return {"engine": engine, "hand": hand, "scoop": scoop, "control_steps": control_steps,
            "physics_steps": control_steps * substeps, "repeats": repeats,
            "env_seconds": t_env, "raw_seconds": t_raw,
            "env_us_per_physics_step": 1e6 * t_env / (control_steps * substeps),
            "raw_us_per_physics_step": 1e6 * t_raw / (control_steps * substeps),
            "overhead_ratio": t_env / t_raw, "overhead_percent": 100.0 * (t_env / t_raw - 1.0)}


def bench_grasp_overhead(hand: str, scoop: str, repeats: int, seed: int = 0, solver=None,
                         engine: str = "pybullet") -> dict:
    """(b) during a grasp: ``env.step`` through one scripted trial against a raw replay of the same motion.

    The trial is recorded once (the wrist target and closure the env sends each control step).
    The replay rebuilds the same scene and sends only those commands, then steps: the
    wrist moves (PyBullet's ``changeConstraint``, MuJoCo's servo targets) and the physics steps, nothing
    read back.
    Both runs must end in the same object pose (the replay is the same physics); the controller
    is not timed in either.
    """
    import numpy as np

    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.rollout import run_episode

    env = ScoopGraspEnv(hand=hand, scoop=scoop, object=BENCH_OBJECT, solver=solver, engine=engine)
    try:
        obs, info = env.reset(seed=seed)
        actions, commands = [], []
        trial_hand = env.hand
        glide = trial_hand.glide_wrist

        def recording_glide(end, substeps, step):
            commands.append((trial_hand.sigma, end))
            glide(end, substeps, step)

        trial_hand.glide_wrist = recording_glide
        trial = run_episode(env, ScoopGraspController(env.control_dt), start=(obs, info),
                            on_step=lambda steps, action, *_: actions.append(action))
        substeps = env.world.settings.substeps

        def stepped():
            env.reset(seed=seed)
            t0 = time.perf_counter()
            for action in actions:
                env.step(action)
            elapsed = time.perf_counter() - t0
            return elapsed, env.world.object_pose()

        def replay():
            env.reset(seed=seed)
            replayed, step = env.hand, env.world.physics_step
            t0 = time.perf_counter()
            for sigma, end in commands:
                replayed.set_closure(sigma)
                replayed.glide_wrist(end, substeps, step)
            elapsed = time.perf_counter() - t0
            return elapsed, env.world.object_pose()

        stepped()  # warm-up
        env_runs, raw_runs = zip(*[(stepped(), replay()) for _ in range(repeats)], strict=True)  # interleaved
    finally:
        env.close()
    same = all(np.array_equal(a[1][0], b[1][0]) and np.array_equal(a[1][1], b[1][1])
               for a, b in zip(env_runs, raw_runs, strict=True))
    if not same:
        raise RuntimeError("the raw replay did not reproduce the env's trial: the overhead figure would compare "
                           "different physics")
    t_env = statistics.median(t for t, _ in env_runs)
    t_raw = statistics.median(t for t, _ in raw_runs)
    physics_steps = len(commands) * substeps
    return {"engine": engine, "hand": hand, "scoop": scoop, "object": BENCH_OBJECT, "seed": seed,
            "control_steps": len(commands),
            "physics_steps": physics_steps, "success": trial.success, "repeats": repeats,
            "env_seconds": t_env, "raw_seconds": t_raw,
            "env_us_per_physics_step": 1e6 * t_env / physics_steps,
            "raw_us_per_physics_step": 1e6 * t_raw / physics_steps,
            "overhead_ratio": t_env / t_raw, "overhead_percent": 100.0 * (t_env / t_raw - 1.0)}


def bench_pool(hand: str, scoop: str, n: int, repeats: int, workers: int = 2, solver=None,
               engine: str = "pybullet") -> dict:
    """(c) The same trial list on ``workers`` processes vs one."""
    from scoop_gym.trials import run_specs

    specs = _specs(hand, scoop, n, solver=solver, engine=engine)
    run_specs(specs[:1], workers=1)  # warm the serial env, as the pool's workers build theirs in the run
    t1, times1 = _median_time(lambda: run_specs(specs, workers=1), repeats)
    tn, timesn = _median_time(lambda: run_specs(specs, workers=workers), repeats)
    return {"engine": engine, "hand": hand, "scoop": scoop, "trials": n, "repeats": repeats, "workers": workers,
            "serial_seconds": t1, "pool_seconds": tn, "speedup": t1 / tn, "efficiency": t1 / tn / workers,
            "serial_all_seconds": times1, "pool_all_seconds": timesn}


def _busy_loop(n: int) -> int:
    """Pure-Python CPU work with no memory traffic (the machine's own scaling reference)."""
    total = 0
    for i in range(n):
        total += i
    return total


def bench_machine_scaling(workers: int = 2, n: int = 10_000_000, repeats: int = 3) -> dict:
    """(c) reference: the same CPU-bound loop ``workers`` times in one process vs on ``workers`` processes.

    On a virtual machine the cores may be SMT siblings or shared with neighbours: this is the most
    any pool can scale there, to read the trial pool's speed-up against.
    """
    from concurrent.futures import ProcessPoolExecutor

    t1, times1 = _median_time(lambda: [_busy_loop(n) for _ in range(workers)], repeats)
    with ProcessPoolExecutor(workers) as pool:
        list(pool.map(_busy_loop, [1000] * workers))  # start the workers outside the timing
        tn, timesn = _median_time(lambda: list(pool.map(_busy_loop, [n] * workers)), repeats)
    return {"workers": workers, "serial_seconds": t1, "pool_seconds": tn, "speedup": t1 / tn,
            "serial_all_seconds": times1, "pool_all_seconds": timesn}


def format_report(result: dict) -> str:
    """Human-readable lines of a ``run`` result."""
    m = result["machine"]
    load = m.get("load_average")
    mujoco = f", MuJoCo {m['mujoco']}" if m.get("mujoco") and "mujoco" in result.get("engines", []) else ""
    lines = [f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, PyBullet {m['pybullet']}{mujoco}"
             + (f", load average {load[0]:.2f} at start" if load else ""),
             f"mode: {'quick' if result['quick'] else 'full'}"]
    stamp = result.get("provenance")
    if stamp is not None:  # files from before the lock lack it
        lock = "the lock's" if stamp["dependencies"] == stamp["lock"] else f"not the lock ({stamp['lock']})"
        lines.append(f"dependencies: {stamp['dependencies']}, {lock}; physics version {stamp['physics_version']}")
    physics = result.get("physics")
    if physics is not None:
        from scoop_gym.sim.settings import SolverSettings

        settings = SolverSettings(**{"cone_friction": True, **physics})  # files from before version 2: the cone
        engines = result.get("engines") or ["pybullet"]
        labels = settings.label if engines == ["pybullet"] else \
            "; ".join(f"{engine} {settings.label_on(engine)}" for engine in engines)
        lines.append(f"physics: {labels}, {settings.substeps} physics steps per control step")
    lines += ["", "(a) scripted trials, one process:"]
    for r in result["trials"]:
        lines.append(f"    {r.get('engine', 'pybullet'):<8} {r['hand']:<8} {r['scoop']:<3} "
                     f"{r['trials_per_s_per_core']:6.2f} trials/s/core "
                     f"({r['ms_per_trial']:.0f} ms/trial, {r['control_steps_per_trial']:.0f} control steps, "
                     f"{r['successes']}/{r['trials']} successes)")
    for title, key in (("hand holding still", "env_overhead"), ("one scripted grasp, raw replay of its commands",
                                                                  "grasp_overhead")):
        lines.append(f"(b) env.step vs raw stepping, {title}:")
        for r in result.get(key, []):
            lines.append(f"    {r.get('engine', 'pybullet'):<8} {r['hand']:<8} {r['scoop']:<3} "
                         f"{r['env_us_per_physics_step']:6.1f} vs "
                         f"{r['raw_us_per_physics_step']:6.1f} us/physics step -> overhead ratio "
                         f"{r['overhead_ratio']:.3f} ({r['overhead_percent']:+.1f}%)")
    if result.get("training_trials"):
        lines.append("(d) scripted trials on the training objects, one process; trial time over raw physics:")
        for r in result["training_trials"]:
            lines.append(f"    {r['engine']:<8} {r['hand']:<8} {r['scoop']:<3} "
                         f"{r['trials_per_s_per_core']:6.2f} trials/s/core ({r['trials']} trials, "
                         f"{r['ms_per_trial']:.0f} ms/trial) -> {r['physics_ratio']:.3f}x "
                         f"the raw physics steps")
    pools = result["pool"]
    if pools is None:
        lines.append("(c) pool scaling: skipped (one core)")
    else:
        for p in pools if isinstance(pools, list) else [pools]:  # one dict in files of a single engine
            lines.append(f"(c) {p.get('engine', 'pybullet')}: {p['trials']} {p['hand']} trials: 1 worker "
                         f"{p['serial_seconds']:.2f} s, {p['workers']} workers {p['pool_seconds']:.2f} s -> "
                         f"speed-up {p['speedup']:.2f}x")
        m = result.get("machine_scaling")
        if m is not None:
            lines.append(f"    machine reference, a CPU-bound loop on {m['workers']} processes: speed-up "
                         f"{m['speedup']:.2f}x (the most a pool gets here)")
    for r in result.get("engine_ratios", []):
        training = r.get("training_trials_per_s_ratio")
        lines.append(f"{r['engine']} / {r['over']}, {r['hand']}: {r['trials_per_s_ratio']:.2f}x the trials/s/core"
                     + (f" ({BENCH_OBJECT}), {training:.2f}x on the training objects" if training else ""))
    return "\n".join(lines)


def run(quick: bool = False, solver=None, engines=("pybullet",)) -> dict:
    """Run the benchmarks, print the report, return the figures.

    Args:
        quick: fewer trials and repeats (about a minute on 2 cores instead of several).
        solver: physics settings of every measure (default: the env's, ``SolverSettings()``).
        engines: the engines to measure, each through every measure in this one run (so that their ratios
            compare the same machine state).

    Returns:
        ``{"machine", "quick", "engines", "trials": [(a) per engine and hand], "env_overhead": [(b), hand still],
        "grasp_overhead": [(b), one grasp], "training_trials": [(d) per engine and hand],
        "pool": [(c) per engine, and MuJoCo's longer list] or None,
        "machine_scaling": (c)'s reference, when there are 2 cores}``; with two engines also ``"engine_ratios"``
        (trials/s/core of each engine over the first's, per hand).
    """
    from scoop_gym.sim import check_engine

    engines = [check_engine(e) for e in engines]
    trials, repeats = (6, 3) if quick else (20, 5)
    grasp_repeats = 5 if quick else 15  # one trial each, about a second per repeat pair
    control_steps = 80 if quick else 160
    pool_trials = 8 if quick else 24
    from scoop_gym.sim.settings import SolverSettings

    physics = vars(solver or SolverSettings())
    stamp = {k: v for e in engines for k, v in result_stamp(e).items()}
    result: dict = {"machine": machine_info(), "provenance": {**stamp, "lock": describe()["lock"]},
                    "quick": bool(quick), "physics": physics, "engines": engines, "trials": [],
                    "env_overhead": [], "grasp_overhead": [], "training_trials": [], "pool": None}
    # Interleaved per hand, so that the engines' figures fall in the same stretch of the machine's load.
    for hand, scoop in BENCH_SCOOPS.items():
        for engine in engines:
            result["trials"].append(bench_trials(hand, scoop, trials, repeats, solver, engine))
    for hand, scoop in BENCH_SCOOPS.items():
        for engine in engines:
            result["env_overhead"].append(bench_env_overhead(hand, scoop, control_steps, repeats, solver, engine))
            result["grasp_overhead"].append(bench_grasp_overhead(hand, scoop, grasp_repeats, solver=solver,
                                                                 engine=engine))
    per_object = 1 if quick else 3  # 10 or 30 trials: issue 24's "30 SSG trials on the training objects"
    for hand, scoop in BENCH_SCOOPS.items():
        for engine in engines:
            result["training_trials"].append(bench_training_trials(hand, scoop, per_object, repeats, solver, engine))
    if result["machine"]["cores"] >= 2:
        sizes = [(e, pool_trials) for e in engines]
        if "mujoco" in engines:
            sizes.append(("mujoco", MUJOCO_POOL_FACTOR * pool_trials))
        result["pool"] = [bench_pool("ssg", BENCH_SCOOPS["ssg"], n, repeats, solver=solver, engine=e)
                          for e, n in sizes]
        result["machine_scaling"] = bench_machine_scaling()
    if len(engines) > 1:
        rate = {(r["engine"], r["hand"]): r["trials_per_s_per_core"] for r in result["trials"]}
        training = {(r["engine"], r["hand"]): r["trials_per_s_per_core"] for r in result["training_trials"]}
        result["engine_ratios"] = [{"hand": hand, "engine": e, "over": engines[0],
                                    "trials_per_s_ratio": rate[(e, hand)] / rate[(engines[0], hand)],
                                    "training_trials_per_s_ratio": training[(e, hand)] / training[(engines[0], hand)]}
                                   for hand in BENCH_SCOOPS for e in engines[1:]]
    print(format_report(result))
    return result
