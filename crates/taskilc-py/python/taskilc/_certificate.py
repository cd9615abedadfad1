"""`taskilc.Certificate`: what `Experiment.certify` returns, a dict with certificate.json's keys
(the growth direction's signals as numpy arrays) that a notebook shows as a summary."""

from __future__ import annotations

from typing import Any


class Certificate(dict):  # type: ignore[type-arg]
    """The convergence certificate of an experiment's learning: a dict with the keys of
    `taskilc certify`'s certificate.json (verdict, spectral_radius, norm, predicted, ...)."""

    def _repr_html_(self) -> str:
        from ._display import certificate_html

        return certificate_html(self)

    def __repr__(self) -> str:
        from ._display import num

        return (
            f"<taskilc.Certificate {self.get('experiment', '')!r}: {self.get('verdict', '')}; "
            f"spectral radius {num(self.get('spectral_radius'), 6) or 'none'}, "
            f"norm {num(self.get('norm'), 6) or 'none'}>"
        )

    def to_dict(self) -> "dict[str, Any]":
        """A plain dict of the same keys."""
        return dict(self)
