"""The script ``panel serve`` runs, once per browser session.

    panel serve rda_app/app.py --static-dirs rda-static=static

(from the repository root; see the README, "The app").
"""

import sys
from pathlib import Path

try:
    from rda_app.document import frozen_models, skip_session_validation
    from rda_app.shell import build_app
except ModuleNotFoundError:  # running from a checkout that is not pip-installed
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from rda_app.document import frozen_models, skip_session_validation
    from rda_app.shell import build_app

skip_session_validation()
with frozen_models():
    build_app().servable()
