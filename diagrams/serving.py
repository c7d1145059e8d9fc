"""What the diagram scripts share: keeping a Meshcat page up until asked to stop."""

import time


def serve(meshcat, name, duration=None):
    """Print where to look, then wait for ``duration`` seconds (forever if None) or Ctrl-C."""
    print(f"{name}: open {meshcat.web_url()} (Ctrl-C to end)", flush=True)
    start = time.monotonic()
    try:
        while duration is None or time.monotonic() - start < duration:
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    return 0
