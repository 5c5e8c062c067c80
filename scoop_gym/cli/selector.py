"""``scoop-gym collect``, ``train-selector``, ``select`` and ``evaluate-selector``: the scoop selector's data,
training, picks and evaluation."""

from __future__ import annotations

import argparse
from pathlib import Path

from scoop_gym.cli.common import add_backend_args, add_engine_arg, check_positive, check_positives
from scoop_gym.runlock import exclusive_run


def add_commands(sub) -> None:
    _add_collect(sub)
    _add_train_selector(sub)
    _add_select(sub)
    _add_evaluate_selector(sub)


def _add_collect(sub) -> None:
    p = sub.add_parser("collect", help="collect voxel grids labelled with every scoop's success rate",
                       description="For ENTRIES random scenes per object (wall direction and object yaw "
                                   "uniform), store the depth camera's voxel grid (plus AUGMENT augmented "
                                   "copies) and each scoop's success over TRIALS scripted trials to "
                                   "OUT/entries.jsonl. Resumes; OUT/dataset.json keeps the settings.")
    p.add_argument("--hand", required=True, help="ssg or softhand")
    p.add_argument("--scoops", default=None,
                   help="scoop names, none, or catalog JSON paths (default: the hand's catalog, e.g. 1A,1B,1C,OS)")
    p.add_argument("--objects", default="training", help="set name, comma list or YAML (default: training)")
    p.add_argument("--entries", type=int, default=10, help="scenes per object (default: 10)")
    p.add_argument("--trials", type=int, default=3, help="trials per scoop and scene (default: 3)")
    p.add_argument("--augment", type=int, default=2, help="augmented copies per grid (default: 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenes (default: 0)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_backend_args(p)
    add_engine_arg(p, "the scenes and trials")
    p.add_argument("--out", required=True, help="dataset folder")
    p.set_defaults(func=cmd_collect)


def cmd_collect(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.collect import CollectSettings, collect
    from scoop_gym.design import CATALOGS, check_hand
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    check_positives(args, "--entries", "--trials", "--workers")
    if args.augment < 0:
        raise ValueError(f"--augment must be >= 0, got {args.augment}")
    scoops = args.scoops or ",".join(CATALOGS[hand])
    settings = CollectSettings(hand=hand, scoops=scoops, objects=args.objects, entries_per_object=args.entries,
                               trials=args.trials, augment=args.augment, seed=args.seed, engine=args.engine)
    with exclusive_run(args.out):  # one writer per dataset folder: two would append every scene twice
        n = collect(settings, args.out, workers=args.workers or default_workers(), progress=True,
                    backend=args.backend, address=args.address)
    from scoop_gym.agents.selector.data import LABELS_FILE, label_report, label_summary
    from scoop_gym.atomic import atomic_write_json

    summary = label_summary(args.out)
    atomic_write_json(Path(args.out) / LABELS_FILE, summary)
    print(label_report(summary))
    print(f"{n} scenes -> {Path(args.out) / 'entries.jsonl'}; label summary -> {Path(args.out) / LABELS_FILE}")
    return 0


def _add_train_selector(sub) -> None:
    p = sub.add_parser("train-selector", help="train the VoxNet-style CNN that predicts each scoop's success",
                       description="Fit the 3-D CNN of SPEC §2 (sigmoid outputs, BCE, Adam) to a collected "
                                   "dataset; a seeded validation split of whole scenes drives early stopping. "
                                   "Writes the checkpoint (weights_only-loadable) and a learning-curve PNG.")
    p.add_argument("data", metavar="DATA", help="dataset folder written by scoop-gym collect")
    p.add_argument("--out", required=True, help="checkpoint path, e.g. runs/ssg/selector.pt")
    p.add_argument("--seed", type=int, default=0, help="seed of split, shuffles and weights (default: 0)")
    p.add_argument("--epochs", type=int, default=200, help="most epochs (default: 200; early stopping ends sooner)")
    p.add_argument("--patience", type=int, default=15, help="epochs without a better validation loss (default: 15)")
    p.add_argument("--batch-size", type=int, default=32, help="grids per Adam step (default: 32)")
    p.add_argument("--lr", type=float, default=1e-3, help="Adam learning rate (default: 0.001)")
    p.add_argument("--val-fraction", type=float, default=0.2, help="share of scenes held out (default: 0.2)")
    p.set_defaults(func=cmd_train_selector)


def cmd_train_selector(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.train import fit_report, learning_curve_png, save_checkpoint, train_selector
    from scoop_gym.atomic import atomic_write_bytes

    check_positives(args, "--epochs", "--patience", "--batch-size")
    data = load_dataset(args.data)
    result = train_selector(data.X, data.Y, groups=data.groups, seed=args.seed, epochs=args.epochs,
                            batch_size=args.batch_size, lr=args.lr, val_fraction=args.val_fraction,
                            patience=args.patience, progress=True)
    meta = result.meta(scoop_names=data.scoops, hand=data.hand, dataset=str(args.data),
                       catalog=data.settings.get("catalog"), scenes=int(data.groups.max()) + 1)
    out = save_checkpoint(args.out, result.model, meta)
    curve = Path(out).with_suffix(".png")
    atomic_write_bytes(curve, learning_curve_png(result.history, f"{data.hand} selector"))
    print(fit_report(result))
    print(f"-> {out} (learning curve: {curve})")
    return 0


def _add_select(sub) -> None:
    p = sub.add_parser("select", help="pick the scoop for objects with a trained selector",
                       description="For SCENES random scenes per object (wall direction and object yaw drawn "
                                   "from SEED), look with the depth camera, predict every scoop's success and "
                                   "print the best; rows go to OUT as JSON.")
    p.add_argument("--model", required=True, help="checkpoint from scoop-gym train-selector")
    p.add_argument("--objects", required=True, help="set name, comma list or YAML of objects")
    p.add_argument("--hand", default=None, help="check that the model is for this hand")
    p.add_argument("--scenes", type=int, default=1, help="scenes per object (default: 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenes (default: 0)")
    p.add_argument("--out", default=None, help="JSON rows (default: next to the model, select.json)")
    p.set_defaults(func=cmd_select)


def cmd_select(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.predict import select_scenes
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.atomic import atomic_write_json
    from scoop_gym.objects import resolve_objects

    check_positive("--scenes", args.scenes)
    model, meta = load_checkpoint(args.model)
    hand, names = meta.get("hand"), meta.get("scoop_names")
    if hand is None or names is None:
        raise ValueError(f"{args.model} does not say which hand and scoops it predicts for")
    if args.hand is not None and args.hand.strip().lower() != hand:
        raise ValueError(f"{args.model} is a {hand} selector, not {args.hand}")
    rows = select_scenes(model, hand, names, resolve_objects(args.objects), args.scenes, args.seed)
    width = max(len(r["scene"]) for r in rows)
    print(f"{'scene':<{width}} selected " + " ".join(f"{n:>8}" for n in names))
    for r in rows:
        print(f"{r['scene']:<{width}} {r['selected']:>8} " + " ".join(f"{r['predicted'][n]:>8.0%}" for n in names))
    out = Path(args.out) if args.out else Path(args.model).with_name("select.json")
    atomic_write_json(out, rows)
    print(f"-> {out}")
    return 0


def _add_evaluate_selector(sub) -> None:
    p = sub.add_parser("evaluate-selector", help="score a selector's picks on new scenes against baselines",
                       description="On the scenes of TEST (a collected dataset, e.g. of the novel objects), "
                                   "compare the CNN's pick with random, best-on-average, nearest neighbour on "
                                   "object dimensions and the oracle: top-1 agreement, regret, success.")
    p.add_argument("--model", required=True, help="checkpoint from scoop-gym train-selector")
    p.add_argument("--train", required=True, help="the dataset the selector was trained on")
    p.add_argument("--test", required=True, help="a dataset of new scenes, same hand and scoops")
    p.add_argument("--reference", default=None,
                   help="compare the selected scoop with this one (default: the hand's original, OS on the SSG, "
                        "or none on the SoftHand, when the catalog has it)")
    p.add_argument("--out", default=None, help="output folder (default: TEST/selection)")
    p.set_defaults(func=cmd_evaluate_selector)


def cmd_evaluate_selector(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.evaluate import evaluate_selection, plot_png, report
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text
    from scoop_gym.design import NO_SCOOP_NAME, ORIGINAL_SCOOP

    model, meta = load_checkpoint(args.model)
    train, test = load_dataset(args.train), load_dataset(args.test)
    if meta.get("scoop_names") != test.scoops:
        raise ValueError(f"{args.model} predicts {meta.get('scoop_names')}, the test data has {test.scoops}")
    reference = args.reference
    if reference is None:
        original = ORIGINAL_SCOOP.get(test.hand) or NO_SCOOP_NAME
        reference = original if original in test.scoops else None
    result = evaluate_selection(model, train, test, reference=reference)
    out = Path(args.out) if args.out else Path(args.test) / "selection"
    atomic_write_json(out / "selection.json", result)
    atomic_write_text(out / "selection.md", report(result))
    atomic_write_bytes(out / "selection.png", plot_png(result))
    print(report(result))
    print(f"-> {out}")
    return 0
