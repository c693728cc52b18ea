"""caoa.dataset: a .caoads dataset as samples (views) and fixed-size NumPy batches (capsules)."""
import json

import numpy as np
import pytest

import caoa


def test_reader_matches_the_manifest(dataset):
    reader = caoa.DatasetReader(str(dataset["dir"]), dataset["name"])
    manifest = json.loads(next(dataset["dir"].glob("tiny.*.manifest.json")).read_text())
    assert reader.kind == "s2c" and len(reader) > 0 and reader.num_shards == 1
    assert [e["sample_id"] for e in reader.entries] == [s["id"] for s in manifest["samples"]]
    assert [(e["num_object"], e["num_context"], e["num_target"]) for e in reader.entries] == \
        [(s["object"], s["context"], s["target"]) for s in manifest["samples"]]
    sample = reader[0]
    entry = reader.entry(0)
    assert sample.sample_id == entry["sample_id"]
    assert sample.object.shape == (entry["num_object"], 3) and sample.object.dtype == np.float32
    assert sample.context.shape == (entry["num_context"], 3)
    assert sample.target.shape == (entry["num_target"], 3) and entry["num_target"] == 512
    assert sample.object.base is sample  # A view of the sample read.
    features = sample.input_features()
    assert features.shape == (entry["num_object"] + entry["num_context"], 4)
    np.testing.assert_array_equal(features[: entry["num_object"], 3], 1.0)
    assert reader[-1].sample_id == reader.entry(len(reader) - 1)["sample_id"]
    with pytest.raises(IndexError):
        reader[len(reader)]
    split = reader.indices_of_split("train")
    assert split.dtype == np.int64 and all(reader.entry(int(i))["split"] == "train" for i in split)


def test_batches_have_fixed_shapes_and_own_their_buffers(dataset):
    reader = caoa.DatasetReader(str(dataset["dir"]), dataset["name"])
    loader = caoa.BatchLoader(reader, batch_size=2, object_points=64, context_points=32,
                              target_points=128, split="", seed=5)
    batches = list(loader)
    assert len(batches) == len(loader) == (len(reader) + 1) // 2
    for batch in batches:
        b = batch["indices"].shape[0]
        assert batch["inputs"].shape == (b, 96, 4) and batch["inputs"].dtype == np.float32
        assert batch["targets"].shape == (b, 128, 3) and batch["centers"].shape == (b, 3)
        assert batch["indices"].dtype == np.int64
        assert type(batch["inputs"].base).__name__ == "PyCapsule"  # No copy of the C++ buffer.
        assert not batch["inputs"].flags.owndata
        assert set(np.unique(batch["inputs"][:, :, 3])) <= {-1.0, 1.0}
    seen = np.concatenate([b["indices"] for b in batches])
    assert sorted(seen.tolist()) == list(range(len(reader)))
    # Seeded: epoch e is the same batches whatever came before; another epoch, another order.
    first = [b["indices"].tolist() for b in loader.epoch(0)]
    assert first == [b["indices"].tolist() for b in batches]
    again = caoa.BatchLoader(reader, batch_size=2, object_points=64, context_points=32,
                             target_points=128, split="", seed=5)
    np.testing.assert_array_equal(next(iter(again))["inputs"], batches[0]["inputs"])


def test_loader_options_are_checked(dataset):
    reader = caoa.DatasetReader(str(dataset["dir"]), dataset["name"])
    with pytest.raises(caoa.InputError):
        caoa.BatchLoader(reader, batch_size=0)
    with pytest.raises(TypeError, match="batchsize"):
        caoa.BatchLoader(reader, batchsize=2)
    with pytest.raises(caoa.InputError) as error:
        caoa.DatasetReader(str(dataset["dir"]), "missing")
    assert str(dataset["dir"]) in str(error.value)
