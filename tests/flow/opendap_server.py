"""A real OPeNDAP server on 127.0.0.1 for tests: xpublish with its OPeNDAP plugin (xpublish-opendap), run by
uvicorn in a thread. pydap 3.5's server was tried first: libnetcdf's DAP client cannot parse the DAS it writes
for the CMEMS file (unescaped quotes in crs_wkt), and it fails on the scalar spatial_ref variable."""
from __future__ import annotations

import contextlib
import socket
import threading
import time

import pytest


def servable(ds):
    """A dataset as xpublish-opendap can serve it to libnetcdf's DAP client, the values and attributes
    untouched (met.no's int16 _FillValue 1e37 too, which the client casts into a random int16: the fetcher
    reads the declared fill from the DAS):
    - its coordinates as variables (the plugin serves data variables and dimensions only, so a ROMS file's
      2-D lon_rho/lat_rho would be missing);
    - a 0-d variable (ROMS's hc, theta_s, Vtransform...) as a 1-element array on a dimension `one`: the
      plugin declares it a Grid without maps but sends it as an array, and libnetcdf's client then fails
      every read of the dataset ("index exceeds dimension bounds");
    - text variables (FVCOM's Times) left out: the plugin cannot serve a character array, and every read
      of the dataset then fails;
    - the dimension of a variable of more dimensions named like it (FVCOM's siglay(siglay, node)) renamed
      `<name>_dim`: the plugin serves siglay as a map of 20 x 551 values and libnetcdf's client crashes
      (a double free) reading the dataset."""
    ds = ds.reset_coords()
    ds = ds.drop_vars([name for name, var in ds.variables.items() if var.dtype.kind in "SUO"])
    scalars = [name for name, var in ds.variables.items() if var.ndim == 0]
    clash = {name: f"{name}_dim" for name, var in ds.variables.items() if var.ndim > 1 and var.dims[0] == name}
    if clash:
        ds = ds.rename_dims(clash)
    if scalars:
        ds = ds.assign({name: ds[name].expand_dims("one") for name in scalars})
    return ds


@contextlib.contextmanager
def opendap_server(datasets: dict, port: int = 0):
    """Serve {name: xarray.Dataset} (on `port`, or any free one); yields a function name -> the dataset's OPeNDAP
    address. A server stopped and started again on its port is one server that was down a while."""
    try:
        import uvicorn
        import xpublish
        import xpublish_opendap  # noqa: F401  (the plugin xpublish finds by entry point)
    except ImportError as exc:
        import os

        if os.environ.get("CI") == "true":
            raise
        pytest.skip(f"no OPeNDAP server to test against ({exc}): pip install -e '.[test]'")
    rest = xpublish.Rest(datasets)
    if not port:
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
        sock.close()
    server = uvicorn.Server(uvicorn.Config(rest.app, host="127.0.0.1", port=port, log_level="error"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the OPeNDAP test server did not start")
        time.sleep(0.02)
    try:
        yield lambda name: f"http://127.0.0.1:{port}/datasets/{name}/opendap"
    finally:
        server.should_exit = True
        thread.join(10)


@contextlib.contextmanager
def black_hole():
    """A server that accepts connections and never answers; yields its address."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    held = []
    stop = threading.Event()

    def accept():
        sock.settimeout(0.1)
        while not stop.is_set():
            try:
                conn, _ = sock.accept()
                held.append(conn)
            except OSError:
                continue
    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{sock.getsockname()[1]}/datasets/none/opendap"
    finally:
        stop.set()
        thread.join(5)
        for c in held:
            c.close()
        sock.close()
