"""LeRobot's CLI parsers get the same help texts from draccus with the per-class source cache in place."""

from __future__ import annotations

import dataclasses
import inspect

import draccus
import pytest
from draccus.wrappers import docstring
from lerobot.configs.policies import PreTrainedConfig

import val_lerobot.policies  # noqa: F401  (installs the cache, as LeRobot's plugin discovery does)
from val_lerobot.draccus_help import _SourceCachingInspect, cache_help_sources
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig


def test_importing_the_policies_installs_the_cache_once():
    assert isinstance(docstring.inspect, _SourceCachingInspect)
    cached = docstring.inspect
    assert cache_help_sources() and docstring.inspect is cached  # idempotent
    assert docstring.inspect.getmro is inspect.getmro  # everything but getsource is inspect's own


def test_help_texts_are_the_uncached_ones_and_each_class_is_read_once(monkeypatch):
    fields = [(cls, f.name) for cls in (VQVAEConfig, AWACConfig) for f in dataclasses.fields(cls)]
    monkeypatch.setattr(docstring, "inspect", inspect)  # draccus as it comes
    uncached = [docstring.get_attribute_docstring(cls, name) for cls, name in fields]
    assert sum(bool(d.docstring_below) for d in uncached) >= 20  # real help texts were compared

    monkeypatch.setattr(docstring, "inspect", _SourceCachingInspect())
    assert [docstring.get_attribute_docstring(cls, name) for cls, name in fields] == uncached
    info = docstring.inspect.getsource.cache_info()
    classes = {c for cls in (VQVAEConfig, AWACConfig) for c in cls.__mro__}
    assert info.currsize <= len(classes) and info.hits > len(fields)  # each class source read once, then reused


def test_the_parser_of_a_lerobot_cli_config_reads_our_options_with_the_cache():
    @dataclasses.dataclass
    class Job:
        policy: PreTrainedConfig | None = None

    cfg = draccus.parse(Job, args=["--policy.type=val_vqvae", "--policy.hidden_channels=32", "--policy.device=cpu"])
    assert isinstance(cfg.policy, VQVAEConfig) and cfg.policy.hidden_channels == 32


def test_another_draccus_is_left_alone(monkeypatch):
    monkeypatch.setattr(docstring, "inspect", object())
    assert not cache_help_sources()
    assert not isinstance(docstring.inspect, _SourceCachingInspect)


if __name__ == "__main__":
    raise SystemExit(pytest.main([__file__, "-q"]))
