"""``clvo reproduce``: the paper's experiment as one command.

A plan (``configs/reproduce/*.yaml``, :mod:`.plan`) names the data split, the methods and the
seeds; :mod:`.runs` lists its runs and their configs, :mod:`.execute` executes one (train then
predict the test sequences, or a classical baseline) into ``DIR/runs/METHOD/seedK/`` and skips
or resumes it on a repeat; :mod:`.results`
evaluates every finished run's trajectory files exactly as ``clvo metrics`` does into
``results.json``; :mod:`.figures` and :mod:`.report` turn only those files into the report.
"""
