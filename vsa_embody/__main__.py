"""``python -m vsa_embody`` runs the command line."""

import sys

from .app.cli import main

sys.exit(main())
