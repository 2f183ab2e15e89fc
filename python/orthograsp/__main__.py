"""`python -m orthograsp` = the `orthograsp` command."""
import sys

from .cli import main

sys.exit(main())
