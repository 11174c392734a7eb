"""Recordings as they come in: each reader (``readers``) returns a :class:`~.recording.Recording`
(frames, time stamps, intrinsics, poses where there are any), ``frames`` is the one way a model's
input is made from one, ``interpolate`` gives poses at image times and ``convert`` writes any
recording in KITTI's layout."""
