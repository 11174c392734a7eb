"""Training with PyTorch Lightning (imported only here and only when a command trains)."""
