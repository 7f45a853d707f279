"""``airship-gym evaluate``: score a baseline (or a saved model) with the shared metrics."""

from __future__ import annotations

import argparse
from typing import Any

from airship_gym.checks import MAX_EPISODES, check_env_kwargs, int_in, nonnegative_int
from airship_gym.output import markdown_table, parse_json_dict, print_json


def resolve_policy(name: str, policy_kwargs: dict[str, Any], allow_unnormalized: bool = False):
    """A ``make_policy(env)`` for a baseline name or a saved model path (a model trained with
    VecNormalize needs its statistics unless ``allow_unnormalized``)."""
    from airship_gym.models import load_model_policy
    from baselines import BASELINES, make_baseline

    build, extra = make_baseline, {}
    if name not in BASELINES:
        build, extra = load_model_policy, {"allow_unnormalized": allow_unnormalized}

    def make_policy(env: Any) -> Any:
        try:
            return build(name, env, **policy_kwargs, **extra)
        except TypeError as exc:  # an option the policy does not take
            raise ValueError(f"--policy-kwargs {policy_kwargs}: {exc}") from None

    return make_policy


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy and print the shared metrics")
    p.add_argument("--env", required=True, help="env id, e.g. airship_gym/PVTOLTrack-v0")
    p.add_argument("--policy", required=True, help="baseline name or path to a saved model")
    p.add_argument("--env-kwargs", default=None, help="JSON object of env kwargs")
    p.add_argument("--policy-kwargs", default=None, help="JSON object of policy options")
    p.add_argument("--episodes", type=int_in(1, MAX_EPISODES), default=1,
                   help=f"at most {MAX_EPISODES}")
    p.add_argument("--seed", type=nonnegative_int, default=0)
    p.add_argument("--allow-unnormalized", action="store_true",
                   help="run a VecNormalize-trained model without its missing statistics")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"), default=None)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import airship_gym  # noqa: F401  (registers the envs)
    from airship_gym.evaluation import evaluate
    from baselines import BASELINES

    env_kwargs = check_env_kwargs("--env-kwargs", args.env,
                                  parse_json_dict("--env-kwargs", args.env_kwargs))
    policy_kwargs = parse_json_dict("--policy-kwargs", args.policy_kwargs)
    if args.policy not in BASELINES:  # a model acts with the interface it was trained with
        from airship_gym.models import policy_env_kwargs

        env_kwargs = policy_env_kwargs(args.policy, args.env, env_kwargs)
    result = evaluate(
        args.env,
        resolve_policy(args.policy, policy_kwargs, args.allow_unnormalized),
        env_kwargs=env_kwargs,
        episodes=args.episodes,
        seed=args.seed,
        window=tuple(args.window) if args.window else None,
    )
    mean = result["mean"]
    if args.json:
        print_json({"env_id": args.env, "policy": args.policy, **mean,
                    "per_episode": result["episodes"]})
    else:
        print(markdown_table(["metric", "value"], list(mean.items())))
    return 0
