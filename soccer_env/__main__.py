"""``python -m soccer_env``: the ``soccer`` command line (:mod:`soccer_env.cli`)."""

import sys

from soccer_env.cli import main

sys.exit(main())
