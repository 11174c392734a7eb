"""The pose regressor of CL-VO and DeepVO: two LSTM layers (paper Eq. 7-9), dropout, and a fully
connected layer to the 6-vector [tx, ty, tz, rx, ry, rz] of each relative pose."""

import torch
import torch.nn as nn


class PoseRegressor(nn.Module):
    def __init__(self, in_features: int, hidden: int = 1000, layers: int = 2, dropout: float = 0.2):
        super().__init__()
        self.lstm = nn.LSTM(in_features, hidden, num_layers=layers, batch_first=True, dropout=dropout if layers > 1 else 0.0)
        self.dropout = nn.Dropout(dropout)
        self.fc = nn.Linear(hidden, 6)

    def forward(self, features: torch.Tensor, state=None):
        """(B, T, F) features -> ((B, T, 6) poses, LSTM state (h, c))."""
        out, state = self.lstm(features, state)
        return self.fc(self.dropout(out)), state
