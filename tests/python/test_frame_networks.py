"""The frame stage's networks (AffNet, OriNet) against an independent
implementation of the authors' architecture in PyTorch (Debian's python3-torch),
loaded by torch.load from the published checkpoints, on fixed patches; and the
frames they give an image, against the geometry of a known transformation."""
import math
import os

import cv2
import numpy as np
import pytest

import geodesc

torch = pytest.importorskip("torch", reason="python3-torch (the independent reference) is not installed")
nn = torch.nn

WEIGHTS = os.environ.get("GEODESC_FRAME_WEIGHTS",
                         os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "models"))


def weights(name):
    path = os.path.join(WEIGHTS, name + ".pth")
    if not os.path.exists(path):
        pytest.skip(f"{path} is missing (the published AffNet / OriNet weights live in ../shared/models)")
    return path


class FrameNetFast(nn.Module):
    """AffNetFast / OriNetFast(PS=32) as the authors' architectures.py builds them."""

    def __init__(self, outputs, head_padding):
        super().__init__()
        layers = []
        for cin, cout, stride in ((1, 16, 1), (16, 16, 1), (16, 32, 2), (32, 32, 1), (32, 64, 2), (64, 64, 1)):
            layers += [nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False),
                       nn.BatchNorm2d(cout, affine=False), nn.ReLU()]
        layers += [nn.Dropout(0.25), nn.Conv2d(64, outputs, 8, stride=1, padding=head_padding, bias=True), nn.Tanh(),
                   nn.AdaptiveAvgPool2d(1)]
        self.features = nn.Sequential(*layers)

    def forward(self, x):
        flat = x.view(x.size(0), -1)
        x = (x - flat.mean(1).view(-1, 1, 1, 1)) / (flat.std(1).view(-1, 1, 1, 1) + 1e-7)
        return self.features(x).view(x.size(0), -1)


def reference(kind):
    net = FrameNetFast(3, 0) if kind == "affnet" else FrameNetFast(2, 1)
    net.load_state_dict(torch.load(weights(kind), map_location="cpu")["state_dict"])
    return net.eval()


def fixed_patches():
    """Crops of graf1 (structure) and of seeded noise (raw 0..255 floats)."""
    image = cv2.imread("/usr/share/doc/opencv-doc/examples/data/graf1.png", cv2.IMREAD_GRAYSCALE).astype(np.float32)
    rng = np.random.RandomState(7)
    crops = [image[y:y + 32, x:x + 32] for y, x in zip(rng.randint(0, image.shape[0] - 32, 48),
                                                         rng.randint(0, image.shape[1] - 32, 48))]
    noise = rng.uniform(0, 255, (16, 32, 32)).astype(np.float32)
    return np.concatenate([np.stack(crops), noise]).astype(np.float32)


@pytest.mark.parametrize("kind", ["affnet", "orinet"])
def test_outputs_match_the_reference_architecture(kind):
    patches = fixed_patches()
    with torch.no_grad():
        expected = reference(kind)(torch.from_numpy(patches)[:, None]).numpy()
    ours = geodesc.FrameNetwork(kind, weights(kind), precision="fp32").run(patches)
    assert ours.shape == expected.shape == (len(patches), 3 if kind == "affnet" else 2)
    np.testing.assert_allclose(ours, expected, atol=2e-5, rtol=0)
    assert np.abs(expected).max() > 0.05  # the outputs are not trivially zero


OWN = os.path.join(os.path.dirname(__file__), "..", "..", "models", "frames")


@pytest.mark.parametrize("kind", ["affnet", "orinet"])
def test_the_projects_own_fp16_networks_match_the_reference_architecture(kind):
    """models/frames/ (float16, as train-frames' state dict): torch.load reads them, and the frame stage widens
    them to the same network."""
    path = os.path.join(OWN, kind + ".pth")
    state = torch.load(path, map_location="cpu")
    assert all(v.dtype == torch.float16 for v in state.values())
    net = FrameNetFast(3, 0) if kind == "affnet" else FrameNetFast(2, 1)
    loaded = net.load_state_dict({k: v.float() for k, v in state.items()}, strict=False)
    assert not loaded.unexpected_keys and all("num_batches_tracked" in k for k in loaded.missing_keys)
    net.eval()
    patches = fixed_patches()
    with torch.no_grad():
        expected = net(torch.from_numpy(patches)[:, None]).numpy()
    ours = geodesc.FrameNetwork(kind, path, precision="fp32").run(patches)
    np.testing.assert_allclose(ours, expected, atol=2e-5, rtol=0)
    assert np.abs(expected).max() > 0.05


def test_affnet_shapes_are_the_authors_up_is_up_frames():
    net = geodesc.FrameNetwork("affnet", weights("affnet"), precision="fp32")
    x = net.run(fixed_patches()).astype(np.float64)
    a00, a10, a11 = 1 + x[:, 0], x[:, 1], 1 + x[:, 2]
    det = np.sqrt(np.abs(a00 * a11))
    b = np.abs(a00)
    expected = np.stack([np.stack([b / det, 0 * b], 1), np.stack([a10 * a00 / (b * det), det / b], 1)], 1)
    frames = net.frames(x.astype(np.float32))
    np.testing.assert_allclose(frames, expected, atol=1e-5)
    np.testing.assert_allclose(np.linalg.det(frames), 1, atol=1e-5)


def test_orinet_rotations_are_atan2_of_its_outputs():
    net = geodesc.FrameNetwork("orinet", weights("orinet"), precision="fp32")
    y = net.run(fixed_patches())
    angle = np.arctan2(y[:, 0], y[:, 1])
    r = net.frames(y)
    np.testing.assert_allclose(r[:, 0, 0], np.cos(angle), atol=1e-5)
    np.testing.assert_allclose(r[:, 0, 1], np.sin(angle), atol=1e-5)
    np.testing.assert_allclose(r[:, 1, 0], -np.sin(angle), atol=1e-5)


def test_missing_weights_are_an_oserror(tmp_path):
    with pytest.raises(OSError, match="nope.pth"):
        geodesc.FrameNetwork("affnet", str(tmp_path / "nope.pth"))
    with pytest.raises(ValueError, match="affnet or orinet"):
        geodesc.FrameNetwork("hardnet")
