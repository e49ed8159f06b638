"""FrequencyEncoding: the MC-NeRF's positional encoding of positions and
offsets in metres (sines and cosines at geometric wavelengths, and the
coordinates themselves)."""
import torch
from torch import nn

from ..map_model.positional_encoding import sine_embedding

__all__ = ['FrequencyEncoding']


class FrequencyEncoding(nn.Module):
    """``[x, sin(2 pi x / l_b), cos(2 pi x / l_b)]`` per axis over
    ``bands`` wavelengths ``l_b`` from ``min_wavelength`` up to
    ``max_wavelength`` in geometric steps (DETR's bands, with the
    temperature set by the wavelength ratio), so ``3 + 6 * bands`` values
    for a 3D input: 387 with the paper's 64 bands.

    Args:
        bands (int): wavelengths per axis, >= 1.
        min_wavelength (float): the shortest wavelength, metres.
        max_wavelength (float): the longest (with 1 band: unused), metres.
        include_input (bool): also pass the coordinates themselves.
    """

    def __init__(self, bands: int = 64, min_wavelength: float = 1.0,
                 max_wavelength: float = 1e4, include_input: bool = True):
        super().__init__()
        if bands < 1 or not 0 < min_wavelength <= max_wavelength:
            raise ValueError(f'bands must be >= 1 and 0 < min_wavelength <= '
                             f'max_wavelength, got {bands}, {min_wavelength}'
                             f', {max_wavelength}')
        self.bands = bands
        self.min_wavelength = float(min_wavelength)
        self.max_wavelength = float(max_wavelength)
        self.include_input = include_input
        # wavelength_b = min * T^(b / bands): T reaches max at b = bands - 1
        ratio = self.max_wavelength / self.min_wavelength
        self.temperature = (ratio**(bands / (bands - 1))
                            if bands > 1 else 1.0)

    def out_dims(self, in_dims: int = 3) -> int:
        """Output channels for ``in_dims`` input coordinates."""
        return in_dims * (2 * self.bands + int(self.include_input))

    def forward(self, coords: torch.Tensor) -> torch.Tensor:
        """(..., A) coordinates, metres -> (..., out_dims(A)) encoding."""
        encoding = sine_embedding(coords / self.min_wavelength,
                                  2 * self.bands, self.temperature)
        if not self.include_input:
            return encoding
        return torch.cat([coords, encoding], -1)

    def extra_repr(self) -> str:
        return (f'bands={self.bands}, wavelengths {self.min_wavelength:g} '
                f'to {self.max_wavelength:g} m, include_input='
                f'{self.include_input}')
