"""Run a stored sweep again from its folder alone (``geardyn.recompute(DIR)``).

The store's manifest keeps the whole spec (:meth:`~geardyn.sweeps.spec.SweepSpec.to_dict`,
written with the store); :func:`recompute_sweep` rebuilds it, checks that it is the sweep
the store holds (its content fingerprint), and runs every task again in memory, serially.
Every task goes through the same evaluator and the same assembly
(:func:`~geardyn.sweeps.store.load_results`) as the stored run, so the results are equal
bit for bit; only ``wall_time_s`` (a measured time) and the ``manifest_json`` attribute (the
stored run's counts and times) differ.
"""

from __future__ import annotations

from pathlib import Path

from geardyn.errors import ConfigError

__all__ = ["is_sweep_store", "recompute_sweep", "stored_spec"]


def is_sweep_store(folder) -> bool:
    """Whether ``folder`` holds a sweep store (a ``manifest.json``).

    Parameters
    ----------
    folder
        A folder (str or path).

    Returns
    -------
    bool
    """
    from geardyn.sweeps.store import MANIFEST

    return (Path(folder) / MANIFEST).is_file()


def stored_spec(folder):
    """The :class:`~geardyn.sweeps.spec.SweepSpec` a store in ``folder`` was written from.

    Parameters
    ----------
    folder
        A sweep's output folder.

    Returns
    -------
    SweepSpec

    Raises
    ------
    ConfigError
        No sweep store there, a damaged manifest, one written before stores kept their spec,
        or a spec whose fingerprint is not the store's.
    """
    from geardyn.sweeps.spec import SweepSpec
    from geardyn.sweeps.store import MANIFEST, read_manifest

    manifest = read_manifest(folder)
    if manifest is None:
        raise ConfigError(f"{str(folder)!r} holds no sweep ({MANIFEST} missing)")
    if "spec" not in manifest:
        raise ConfigError(f"{str(Path(folder) / MANIFEST)!r} does not record its spec (a store written before "
                          "geardyn kept it); run the sweep again to recompute it")
    try:
        spec = SweepSpec.from_dict(manifest["spec"])
    except ConfigError as exc:
        raise ConfigError(f"{str(Path(folder) / MANIFEST)!r}: {exc}") from None
    if spec.fingerprint != manifest["spec_fingerprint"]:
        raise ConfigError(f"{str(Path(folder) / MANIFEST)!r}: its spec has fingerprint {spec.fingerprint[:12]}..., "
                          f"not the store's {manifest['spec_fingerprint'][:12]}... (an edited manifest)")
    return spec


def recompute_sweep(folder):
    """Every task of the sweep stored in ``folder``, computed again (serially, in memory).

    Parameters
    ----------
    folder
        A sweep's output folder (``geardyn sweep SPEC --out DIR``, ``run_sweep(out=DIR)``,
        or the ``sweep`` folder of ``geardyn sensitivity --out DIR``).

    Returns
    -------
    xarray.Dataset
        The layout of :func:`~geardyn.sweeps.store.load_results` ``(folder)``, with the same
        values bit for bit (but ``wall_time_s`` and the ``manifest_json`` attribute).

    Raises
    ------
    ConfigError
        See :func:`stored_spec`.
    """
    import warnings

    from geardyn.errors import GeardynWarning
    from geardyn.sweeps.run import run_sweep

    from geardyn.sweeps.store import read_manifest

    spec = stored_spec(folder)
    # whole records of the size the stored run accepted (its --max-store-size is not part of the spec)
    stored_bytes = read_manifest(folder).get("record_bytes")
    with warnings.catch_warnings():  # the shared-input notes were given when the sweep ran
        warnings.simplefilter("ignore", GeardynWarning)
        return run_sweep(spec, executor="serial", max_store_bytes=stored_bytes or None).dataset
