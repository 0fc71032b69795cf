"""What every benchmark shares: the shared data, timing, Markdown, servers in subprocesses.

No measurement lives here.
"""
