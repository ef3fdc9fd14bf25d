"""`paramskill-record`: record scripted-expert demonstrations into a LeRobotDataset v3.

Examples:
    paramskill-record --env button2d --goals corners --episodes-per-goal 100 --repo-id me/button2d_index
    paramskill-record --env peg --goals all --episodes-per-goal 60 --repo-id me/peg --root data/peg --resume
    paramskill-record --repo-id me/button2d_index --root data/b2d --episodes-for-goals r0c0,r2c2
    paramskill-record --repo-id me/button2d_index --root data/b2d --push-only
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from lerobot.utils.constants import HF_LEROBOT_HOME

import sim_envs
from record.goal_episodes import episodes_for_goals, load_metadata
from record.hub import HubPushError, push_dataset
from record.recorder import RecordConfig, record
from sim_envs.goals import GOAL_SETS


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="paramskill-record", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repo-id", required=True, help="dataset repo id, e.g. me/button2d_index")
    parser.add_argument(
        "--root", type=Path, help="local dataset folder (default: $HF_LEROBOT_HOME/<repo-id>)"
    )
    rec = parser.add_argument_group("recording")
    rec.add_argument("--env", choices=sorted(sim_envs.ENV_NAMES), help="environment to record")
    rec.add_argument(
        "--goals",
        default="all",
        help=f"a named set ({', '.join(sorted(GOAL_SETS))}) or a list such as r0c0,r1c2 (default: all)",
    )
    rec.add_argument("--episodes-per-goal", type=int, default=100)
    rec.add_argument("--goal-repr", default="index", choices=["index", "pixel", "onehot"])
    rec.add_argument("--layout", default="grid", choices=["grid", "shift", "column", "scramble", "clump"])
    rec.add_argument("--visual", default="buttons", choices=["buttons", "ducks"])
    rec.add_argument("--seed", type=int, default=0)
    rec.add_argument("--image-width", type=int, default=160)
    rec.add_argument("--image-height", type=int, default=120)
    rec.add_argument(
        "--storage",
        default="images",
        choices=["images", "video"],
        help="images: lossless PNG/TIFF, fastest to read; video: smaller, lossy (default: images)",
    )
    rec.add_argument(
        "--goal-env-state",
        action="store_true",
        help="also write tau as observation.environment_state, where LeRobot's ACT and Diffusion Policy "
        "read it",
    )
    rec.add_argument(
        "--resume", action="store_true", help="continue an existing dataset to the requested count"
    )
    rec.add_argument(
        "--commit-every",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="a killed recording loses at most this many seconds of episodes (default: 10)",
    )
    hub = parser.add_argument_group("hub")
    hub.add_argument("--push", action="store_true", help="push to the Hugging Face Hub after recording")
    hub.add_argument("--private", action="store_true", help="create the Hub repo as private")
    hub.add_argument("--push-only", action="store_true", help="push an existing dataset, record nothing")
    parser.add_argument(
        "--episodes-for-goals",
        metavar="GOALS",
        help="print the episode list of these goals for --dataset.episodes, record nothing",
    )
    return parser


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    root = args.root if args.root is not None else HF_LEROBOT_HOME / args.repo_id
    try:
        if args.episodes_for_goals:
            meta = load_metadata(args.repo_id, root)
            print(
                "[" + ",".join(map(str, episodes_for_goals(meta, args.episodes_for_goals.split(",")))) + "]"
            )
            return 0
        if not args.push_only:
            if args.env is None:
                raise ValueError("--env is required to record (or pass --push-only / --episodes-for-goals)")
            # SIGTERM (e.g. a scheduler stopping the job) commits finished episodes like Ctrl-C does.
            signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
            config = RecordConfig(
                env=args.env,
                repo_id=args.repo_id,
                root=root,
                goals=args.goals,
                episodes_per_goal=args.episodes_per_goal,
                goal_repr=args.goal_repr,
                layout=args.layout,
                visual=args.visual,
                seed=args.seed,
                use_videos=args.storage == "video",
                image_width=args.image_width,
                image_height=args.image_height,
                resume=args.resume,
                commit_every_s=args.commit_every,
                goal_env_state=args.goal_env_state,
            )
            summary = record(config)
            print(summary.table())
            print(f"dataset: {root}")
            if summary.interrupted:
                return 130
        if args.push or args.push_only:
            print(f"pushed: {push_dataset(args.repo_id, root, private=args.private)}")
    except (ValueError, FileExistsError, FileNotFoundError, HubPushError) as err:
        print(f"paramskill-record: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
