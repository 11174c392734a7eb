"""Self-supervised adaptation of a trained CL-VO to a camera's own unlabeled frames (``clvo adapt``)."""
