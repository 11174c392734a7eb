"""The bounded pose regression loss (paper Eq. 3-6)."""

from .bounded import LossTerms, bounded_pose_loss, bounded_pose_loss_terms, pose_error

__all__ = ["LossTerms", "bounded_pose_loss", "bounded_pose_loss_terms", "pose_error"]
