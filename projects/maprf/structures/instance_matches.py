"""InstanceMatches: which of a frame's predictions a matcher keeps, and
what each one explains (the output of every matcher, the input of the
MC-NeRF's neural points and of the pseudo-label fallback)."""
from dataclasses import dataclass, fields

import numpy as np

from .labels2d import NO_INSTANCE
from .map_prediction import MapPrediction

__all__ = ['InstanceMatches']

_ARRAYS = {'kept': np.int64, 'instances': np.int64, 'targets': np.int64,
           'orders': np.int64, 'costs': np.float64,
           'class_costs': np.float64, 'geometric_costs': np.float64}


@dataclass
class InstanceMatches:
    """The kept predictions of one frame, in the matcher's order.

    Attributes:
        token (str): the frame's token.
        num_predictions (int): N, the frame's predicted elements.
        kept (ndarray): (K,) int64 indices of the kept elements in the
            frame's :class:`MapPrediction`, distinct.
        instances (ndarray): (K,) int64 the 2D instance id (scene-wide, as
            in the 2D labels) each kept element explains;
            ``NO_INSTANCE`` (0) where the matcher does not match 2D
            instances.
        targets (ndarray): (K,) int64 what each element was matched to in
            the matcher's own target list (a ray group, a label-set
            element), -1 where nothing.
        orders (ndarray): (K,) int64 the target's equivalent point order
            the element matched best (row of
            :func:`permutation_indices`' tables), -1 where none.
        costs (ndarray): (K,) float64 total matching cost, lower is better.
        class_costs (ndarray): (K,) float64 its class part (weighted).
        geometric_costs (ndarray): (K,) float64 its geometric part
            (weighted; metres times the weight for ray and point costs).
    """

    token: str
    num_predictions: int
    kept: np.ndarray
    instances: np.ndarray
    targets: np.ndarray
    orders: np.ndarray
    costs: np.ndarray
    class_costs: np.ndarray
    geometric_costs: np.ndarray

    def __post_init__(self):
        for name, dtype in _ARRAYS.items():
            setattr(self, name,
                    np.asarray(getattr(self, name), dtype).reshape(-1))
        sizes = {len(getattr(self, name)) for name in _ARRAYS}
        if len(sizes) != 1:
            raise ValueError(f'{self.token}: InstanceMatches fields differ '
                             f'in length: {sorted(sizes)}')
        kept = self.kept
        if len(np.unique(kept)) != len(kept) or (len(kept) and (
                kept.min() < 0 or kept.max() >= self.num_predictions)):
            raise ValueError(
                f'{self.token}: kept indices {kept.tolist()} must be '
                f'distinct and within 0..{self.num_predictions - 1}')

    def __len__(self) -> int:
        return len(self.kept)

    @classmethod
    def empty(cls, token: str, num_predictions: int) -> 'InstanceMatches':
        """Nothing kept."""
        return cls(token, num_predictions, *([] for _ in _ARRAYS))

    @classmethod
    def kept_only(cls, token: str, num_predictions: int, kept,
                  costs) -> 'InstanceMatches':
        """Kept elements without targets (matched to no 2D instance and no
        label element), with their costs as the class part."""
        kept = np.asarray(kept, np.int64).reshape(-1)
        none = np.full(len(kept), -1)
        return cls(token, num_predictions, kept,
                   np.full(len(kept), NO_INSTANCE), none, none, costs, costs,
                   np.zeros(len(kept)))

    @classmethod
    def concatenate(cls, parts) -> 'InstanceMatches':
        """The matches of several parts of one frame's matching, in order
        (the parts share the token and the predictions; kept indices stay
        distinct)."""
        first = parts[0]
        if any(p.token != first.token
               or p.num_predictions != first.num_predictions for p in parts):
            raise ValueError(f'{first.token}: matches of different frames '
                             'or predictions cannot be concatenated')
        return cls(first.token, first.num_predictions, *[
            np.concatenate([getattr(p, name) for p in parts])
            for name in _ARRAYS])

    def subset(self, index) -> 'InstanceMatches':
        """The matches picked by an index array or boolean mask, (K,)."""
        return InstanceMatches(self.token, self.num_predictions, *[
            getattr(self, name)[index] for name in _ARRAYS])

    def select(self, prediction: MapPrediction) -> MapPrediction:
        """The kept elements of the frame's prediction (and their
        features), in match order.

        Args:
            prediction (MapPrediction): the frame's prediction these
                matches were made on.
        """
        if (prediction.token != self.token
                or len(prediction.elements) != self.num_predictions):
            raise ValueError(
                f'matches of {self.token} ({self.num_predictions} '
                f'predictions) applied to {prediction.token} '
                f'({len(prediction.elements)} predictions)')
        return prediction[self.kept]

    def to_json(self) -> dict:
        """A JSON-ready dict (:meth:`from_json` reads it back)."""
        out = dict(token=self.token, num_predictions=self.num_predictions)
        out.update({name: getattr(self, name).tolist() for name in _ARRAYS})
        return out

    @classmethod
    def from_json(cls, raw: dict, where: str = '') -> 'InstanceMatches':
        """The matches of a dict written by :meth:`to_json`.

        Args:
            raw (dict): the dict.
            where (str): the file it came from, for messages.

        Raises:
            ValueError: a key is missing or a field is malformed, naming
                ``where`` and the token.
        """
        names = [f.name for f in fields(cls)]
        missing = [n for n in names if n not in raw] if isinstance(
            raw, dict) else names
        token = raw.get('token', '?') if isinstance(raw, dict) else '?'
        if missing:
            raise ValueError(f'{where}: matches of {token!r} lack {missing}')
        try:
            return cls(**{n: raw[n] for n in names})
        except (TypeError, ValueError) as e:
            raise ValueError(f'{where}: matches of {token!r}: {e}') from None
