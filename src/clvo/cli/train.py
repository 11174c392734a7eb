"""``clvo train``: train CL-VO or DeepVO with the curriculum (PyTorch Lightning)."""

import argparse

from .helpformat import HelpFormatter

HELP = "train CL-VO or DeepVO with the geometry-aware curriculum"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("train", help=HELP, description=HELP + ". Any config key can be overridden as key=value, "
                       "e.g. data.root=runs/synth-demo model.size=tiny curriculum=ga-cl", formatter_class=HelpFormatter)
    p.add_argument("--config", help="YAML run configuration (configs/*.yaml)")
    p.add_argument("--resume", action="store_true", help="continue the run in out= from its last checkpoint")
    p.add_argument("overrides", nargs="*", help="key=value settings")
    return p


def run(args) -> int:
    from ..training.config import load_config
    from ..training.logs import quiet_lightning, stage_summary

    cfg = load_config(args.config, args.overrides)
    from ..training.run import first_process, train

    quiet_lightning()
    out = train(cfg, resume=args.resume)
    if not first_process():  # the summary once, not once a DDP rank
        return 0
    for line in stage_summary(out / "csv"):
        print(line)
    print(f"run written to {out} (checkpoints/last.ckpt, checkpoints/best.ckpt, config.yaml, tb/, csv/)")
    return 0
