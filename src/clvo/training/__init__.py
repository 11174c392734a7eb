"""Training with PyTorch Lightning, of the VO models (``clvo train``) and of the flow prior
(``clvo pretrain-flow``): their datasets, sampler and frame cache, configs, checkpoints and
whole-sequence prediction. Lightning is imported only when a command trains."""
