"""geodesc.Model: a model file's metadata and card, as `geodesc info` gives them."""
import geodesc


def test_shipped_model(extractor, cli):
    model = geodesc.Model()
    assert model.id == extractor.model_id
    assert model.window_k == extractor.window_k > 0
    assert model.architecture == "l2net-v1" and model.patch_size == 32 and model.descriptor_dim == 128
    assert model.steps > 0 and model.steps == model.card["steps"]
    assert str(model.steps) == cli("info", model.path, "--get", "/steps").strip()
    assert geodesc.Model(model.path).id == model.id
