"""`python -m matc` is the `matc` command."""

import sys

from matc.cli import main

sys.exit(main())
