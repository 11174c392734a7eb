"""Data: the synthetic KITTI-format world (``clvo.data.synthetic``) and, later, data set loaders."""
