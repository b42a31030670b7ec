"""Declaration of the active-SLIP model package (read by :mod:`slipkit.models`)."""

from ..models import ModelSpec

MODEL = ModelSpec(
    name="aslip",
    title="Active SLIP: planar SLIP with a series leg actuator (Piovan & Byl 2016)",
    maps=("maps:AslipExactMap", "maps:AslipApproxMap", "maps:YuLiCaiMap"),
    studies=("studies",),
    order=1,
    inputs="inputs:INPUTS",
    kernels=(
        "params.py",
        "_outputs.py",
        "_closed.py",
        "_systems.py",
        "_kernels.py",
        "_approx.py",
        "_planning.py",
        "_foothold.py",
        "compiled.py",
    ),
    envs=(
        ("slipkit/ActiveSlip-v0", "slipkit.envs:ActiveSlipEnv", "slipkit.envs:ActiveSlipVectorEnv"),
        ("slipkit/ActiveSlipTerrain-v0", "slipkit.envs:ActiveSlipTerrainEnv", ""),
    ),
    animations=("aslip=slipkit.animate:aslip_scene", "terrain=slipkit.animate:aslip_scene"),
)
