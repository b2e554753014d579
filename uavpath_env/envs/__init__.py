"""The Gymnasium environments ``UAVPath-v0`` and ``UAVPathWide-v0`` (SPEC §8)."""
