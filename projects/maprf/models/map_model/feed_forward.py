"""The transformer feed-forward block."""
from torch import nn

__all__ = ['FeedForward']


class FeedForward(nn.Sequential):
    """Linear, ReLU, dropout, linear, dropout (no residual).

    Args:
        embed_dims (int): input and output channels.
        hidden_dims (int): hidden channels.
        dropout (float): dropout after each linear layer.
    """

    def __init__(self, embed_dims: int, hidden_dims: int,
                 dropout: float = 0.1):
        super().__init__(nn.Linear(embed_dims, hidden_dims),
                         nn.ReLU(inplace=True), nn.Dropout(dropout),
                         nn.Linear(hidden_dims, embed_dims),
                         nn.Dropout(dropout))
