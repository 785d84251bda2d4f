"""MkDocs hook: links from the docs to repository files outside docs/ are not warnings.

The pages link to files of the repository that the site does not contain (``../results/…``,
``../examples/…``). MkDocs reports those with the same setting as a broken link inside docs/
(``validation.links.not_found``), so that setting stays ``warn`` and this hook lowers to INFO
only the "not found" messages whose target, resolved against docs/, lies outside docs/ and exists
in the repository. Everything else (a missing page or anchor inside docs/, a link to a repository
file that does not exist, the nav, mkdocstrings) stays a warning, which ``mkdocs build --strict``
turns into an error.
"""

from __future__ import annotations

import logging
import os
import re
from typing import Any
from urllib.parse import unquote, urlsplit

# mkdocs/structure/pages.py, _RelativePathTreeprocessor.path_to_url (MkDocs 1.6) logs these two for a relative link
# whose target is not a documentation file (validation.links.not_found and .unrecognized_links respectively):
#   "Doc file '{src}' contains a link '{url}', but the target '{target}' is not found among documentation files."
#   "Doc file '{src}' contains an unrecognized relative link '{url}', it was left as is."  (a link ending in "/")
# Should the text ever change, nothing matches and the message stays a warning: the build fails rather than
# hiding a broken link.
_MESSAGES = re.compile(
    r"^Doc file '(?P<src>[^']+)' contains (?:a link '(?P<url>[^']+)', but the target (?:'[^']+' )?is not found "
    r"among documentation files\.|an unrecognized relative link '(?P<dir>[^']+)', it was left as is\.)"
)


class _OutsideDocsFilter(logging.Filter):
    docs_dir = "docs"

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno == logging.WARNING:
            m = _MESSAGES.match(record.getMessage())
            if m is not None:
                path = urlsplit(m.group("url") or m.group("dir")).path
                docs = os.path.abspath(self.docs_dir)
                target = os.path.normpath(os.path.join(docs, os.path.dirname(m.group("src")), unquote(path)))
                if not target.startswith(docs + os.sep) and os.path.exists(target):
                    record.levelno, record.levelname = logging.INFO, "INFO"
        return True


_FILTER = _OutsideDocsFilter()


def on_config(config: Any, **kwargs: Any) -> None:
    _FILTER.docs_dir = config["docs_dir"]
    logger = logging.getLogger("mkdocs.structure.pages")
    if _FILTER not in logger.filters:
        logger.addFilter(_FILTER)
