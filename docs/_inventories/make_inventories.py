"""Make the intersphinx inventories of ``docs/_inventories`` (run once; the files are committed).

The documentation is built offline (``make docs`` fetches nothing), so intersphinx reads these
small inventories instead of the projects' own ``objects.inv``: each lists the objects these
pages link to, with the address of its page in that project's documentation. Usage::

    python docs/_inventories/make_inventories.py
"""
import zlib
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: project -> (version, [(name, domain:role, uri relative to the project's base address)])
OBJECTS = {
    "python": ("3", [
        ("int", "py:class", "library/functions.html#int"),
        ("float", "py:class", "library/functions.html#float"),
        ("str", "py:class", "library/stdtypes.html#str"),
        ("bool", "py:class", "library/functions.html#bool"),
        ("dict", "py:class", "library/stdtypes.html#dict"),
        ("list", "py:class", "library/stdtypes.html#list"),
        ("tuple", "py:class", "library/stdtypes.html#tuple"),
        ("pathlib.Path", "py:class", "library/pathlib.html#pathlib.Path"),
        ("os.PathLike", "py:class", "library/os.html#os.PathLike"),
        ("ValueError", "py:exception", "library/exceptions.html#ValueError"),
        ("TypeError", "py:exception", "library/exceptions.html#TypeError"),
        ("UserWarning", "py:exception", "library/exceptions.html#UserWarning"),
    ]),
    "numpy": ("2", [
        ("numpy.ndarray", "py:class", "reference/generated/numpy.ndarray.html"),
        ("numpy.random.SeedSequence", "py:class",
         "reference/random/bit_generators/generated/numpy.random.SeedSequence.html"),
        ("numpy.random.Generator", "py:class", "reference/random/generator.html#numpy.random.Generator"),
        ("numpy.random.default_rng", "py:function", "reference/random/generator.html#numpy.random.default_rng"),
    ]),
    "scipy": ("1", [
        ("scipy.linalg.solve_discrete_are", "py:function", "reference/generated/scipy.linalg.solve_discrete_are.html"),
        ("scipy.interpolate.CubicSpline", "py:class", "reference/generated/scipy.interpolate.CubicSpline.html"),
        ("scipy.optimize.brentq", "py:function", "reference/generated/scipy.optimize.brentq.html"),
    ]),
    "xarray": ("2025", [
        ("xarray.Dataset", "py:class", "generated/xarray.Dataset.html"),
        ("xarray.DataArray", "py:class", "generated/xarray.DataArray.html"),
        ("xarray.open_dataset", "py:function", "generated/xarray.open_dataset.html"),
        ("xarray.open_zarr", "py:function", "generated/xarray.open_zarr.html"),
    ]),
    "dask": ("2025", [
        ("distributed.Client", "py:class", "api.html#distributed.Client"),
        ("distributed.LocalCluster", "py:class", "api.html#distributed.LocalCluster"),
    ]),
}


def write(project, version, objects, path):
    head = (f"# Sphinx inventory version 2\n# Project: {project}\n# Version: {version}\n"
            "# The remainder of this file is compressed using zlib.\n").encode()
    body = "".join(f"{name} {role} 1 {uri} -\n" for name, role, uri in sorted(objects)).encode()
    Path(path).write_bytes(head + zlib.compress(body))


if __name__ == "__main__":
    for project, (version, objects) in OBJECTS.items():
        write(project, version, objects, HERE / f"{project}.inv")
        print(f"{project}.inv: {len(objects)} objects")
