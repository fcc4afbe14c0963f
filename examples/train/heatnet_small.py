"""The small HeatNet shipped in models/heatnet-small: an encoder-decoder in the spirit of the
paper's ResNet18 baseline, sized for CPU training on two cores, and the paper's focal
heatmap loss (CenterNet's, as heatpose/heatmap/loss.hpp defines it)."""
import torch
import torch.nn as nn
import torch.nn.functional as F


def conv_bn(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class Residual(nn.Module):
    """ResNet's basic block: two 3x3 convolutions and the identity."""

    def __init__(self, channels: int):
        super().__init__()
        self.a = conv_bn(channels, channels)
        self.b = nn.Sequential(nn.Conv2d(channels, channels, 3, 1, 1, bias=False), nn.BatchNorm2d(channels))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(x + self.b(self.a(x)))


class HeatNetSmall(nn.Module):
    """(N, 3, S, S) normalised RGB -> (N, channels, S/4, S/4) heatmaps in [0, 1] (sigmoid).

    Encoder: strides 2, 4, 8, 16 with a residual block at each of the last three; decoder:
    two nearest-neighbour upsamplings with skip connections back to stride 4."""

    def __init__(self, channels: int, widths=(24, 32, 64, 96), head: int = 48):
        super().__init__()
        w0, w1, w2, w3 = widths
        self.stem = conv_bn(3, w0, 2)
        self.down4 = nn.Sequential(conv_bn(w0, w1, 2), Residual(w1))
        self.down8 = nn.Sequential(conv_bn(w1, w2, 2), Residual(w2))
        self.down16 = nn.Sequential(conv_bn(w2, w3, 2), Residual(w3))
        self.up8 = conv_bn(w3 + w2, w2)
        self.up4 = nn.Sequential(conv_bn(w2 + w1, head), conv_bn(head, head))
        self.head = nn.Conv2d(head, channels, 1)
        nn.init.constant_(self.head.bias, -2.19)  # CenterNet's prior: sigmoid(-2.19) = 0.1

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        f4 = self.down4(self.stem(x))
        f8 = self.down8(f4)
        f16 = self.down16(f8)
        u8 = self.up8(torch.cat([F.interpolate(f16, scale_factor=2.0, mode="nearest"), f8], 1))
        u4 = self.up4(torch.cat([F.interpolate(u8, scale_factor=2.0, mode="nearest"), f4], 1))
        return torch.sigmoid(self.head(u4))


def focal_sums(pred: torch.Tensor, target: torch.Tensor, alpha: float = 2.0, beta: float = 4.0, clamp: float = 1e-4):
    """The two sums of the focal loss and N, the number of positives (target == 1):
    loss = -(positive + negative) / N, or -negative when N == 0 (heatmap/loss.hpp)."""
    p = pred.clamp(clamp, 1.0 - clamp)
    positive_mask = target == 1
    positive = ((1 - p) ** alpha * torch.log(p))[positive_mask].sum()
    negative = ((1 - target) ** beta * p ** alpha * torch.log(1 - p))[~positive_mask].sum()
    return positive, negative, int(positive_mask.sum())


def focal_loss(pred: torch.Tensor, target: torch.Tensor, alpha: float = 2.0, beta: float = 4.0, clamp: float = 1e-4):
    positive, negative, n = focal_sums(pred, target, alpha, beta, clamp)
    return -negative if n == 0 else -(positive + negative) / n


def quality_focal_sum(pred: torch.Tensor, target: torch.Tensor, beta: float = 2.0, clamp: float = 1e-4):
    """The quality focal loss (Li et al. 2020, Generalized Focal Loss) summed over the maps:
    sum |t - p|^beta * BCE(p, t). Its minimum is p = t, so soft (sub-pixel Gaussian) targets
    are learned with their shape, where the focal loss above needs positives equal to 1."""
    p = pred.clamp(clamp, 1.0 - clamp)
    bce = -(target * torch.log(p) + (1 - target) * torch.log(1 - p))
    return ((target - p).abs() ** beta * bce).sum()
