import sys

from record.cli import main

sys.exit(main())
