"""``clvo pretrain-flow``: train the FlowNet2-C/-CS/-CSS cascade (or a FlowNet2-S) on rendered flow pairs."""

import argparse

from .helpformat import HelpFormatter

HELP = "pretrain the FlowNet2-CSS cascade on rendered optical flow (FlowNet2's stacked schedule)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("pretrain-flow", help=HELP, description=HELP + ". Render pairs first with clvo synth --preset flow "
                       "(and flow-walk); any config key can be overridden as key=value, e.g. size=tiny stages.0.steps=500; network=s "
                       "trains a FlowNet2-S, DeepVO's encoder (configs/flownets_tiny_synth.yaml)",
                       formatter_class=HelpFormatter)
    p.add_argument("--config", help="YAML configuration (configs/flownet2_*.yaml)")
    p.add_argument("overrides", nargs="*", help="key=value settings")
    return p


def run(args) -> int:
    from ..training.flow_config import load_flow_config
    from ..training.logs import quiet_lightning

    cfg = load_flow_config(args.config, args.overrides)
    from ..training.flow_pretrain import NETWORKS, pretrain
    from ..training.run import first_process

    quiet_lightning()
    path = pretrain(cfg)
    if first_process():  # once, not once a DDP rank
        print(f"{NETWORKS[cfg.network]} written to {path} (stage runs and config.yaml beside it)")
    return 0
