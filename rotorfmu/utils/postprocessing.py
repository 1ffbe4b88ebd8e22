"""``rotorpy.utils.postprocessing``: a results dict as a table (:func:`rotorfmu.results_to_dataframe`)."""

from ..results import results_to_dataframe


def unpack_sim_data(result):
    """RotorPy's ``unpack_sim_data``: one row per sample, RotorPy's columns (a pandas DataFrame)."""
    return results_to_dataframe(result)


def save_sim_data(result, filename="output.csv"):
    """Write :func:`unpack_sim_data` of ``result`` to ``filename`` (``.csv`` appended if missing); returns the path."""
    filename = str(filename)
    if ".csv" not in filename:
        filename += ".csv"
    unpack_sim_data(result).to_csv(filename)
    return filename


__all__ = ["unpack_sim_data", "save_sim_data"]
