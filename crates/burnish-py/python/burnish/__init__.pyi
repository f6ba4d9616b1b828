"""Type stubs of the burnish package (the extension module burnish._burnish)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
_Side = Union[None, str, Sequence[Tuple[int, ArrayLike]]]

class BurnishError(ValueError):
    """Bad input or an impossible request; the message names the input and the value."""

class Robot:
    """A validated 6-axis serial robot. SI units: metres, radians, seconds, newton metres."""

    @staticmethod
    def preset(name: str) -> Robot:
        """The built-in robot called ``name`` (``Robot.preset_names()``), e.g. ``"irb120"``."""
    @staticmethod
    def preset_names() -> List[str]:
        """The names ``Robot.preset`` accepts."""
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Robot:
        """A robot file (TOML, units in the key names)."""
    @staticmethod
    def from_urdf(
        path: Union[str, PathLike[str]], base_link: Optional[str] = None, tip_link: Optional[str] = None
    ) -> Robot:
        """A URDF's chain from base_link (default: the root) to tip_link (default: the single leaf)."""
    @staticmethod
    def load(
        spec: Union[str, PathLike[str]], base_link: Optional[str] = None, tip_link: Optional[str] = None
    ) -> Robot:
        """A preset name, a robot file (*.toml) or a URDF (*.urdf), as ``burnish --robot``."""
    @property
    def ik_solver(self) -> str:
        """The IK solver chosen at load: ``"opw"``, ``"ur"`` or ``"numeric"``."""
    def with_ik_solver(self, solver: Optional[str] = None) -> Robot:
        """A copy with another IK solver (``"opw"``, ``"ur"``, ``"numeric"``; None: the first that applies)."""
    def describe(self) -> Dict[str, Any]:
        """What ``burnish robot show --json`` prints (name, source, solver, OPW parameters [m], joints in SI with their link masses [kg], payload, IK check)."""
    @property
    def name(self) -> str:
        """The robot's name."""
    @property
    def limits(self) -> FloatArray:
        """Joint ranges, shape (6, 2), ``[min, max]`` per joint [rad]."""
    @property
    def max_speed(self) -> FloatArray:
        """Maximum joint speeds, shape (6,) [rad/s]."""
    @property
    def has_inertia(self) -> bool:
        """Whether the robot has inertial data (for the dynamics)."""
    def fk(self, q: ArrayLike) -> FloatArray:
        """TCP pose, 4x4 homogeneous [m]: q (6,) -> (4, 4); (N, 6) -> (N, 4, 4)."""
    def ik(
        self, pose: ArrayLike, seed: Optional[ArrayLike] = None
    ) -> Union[FloatArray, IkBatch]:
        """Every in-range IK solution [rad]: pose (4, 4) -> (k, 6), nearest the seed first;
        (N, 4, 4) -> an IkBatch, a sequence of N such arrays."""
    def jacobian(self, q: ArrayLike) -> FloatArray:
        """Geometric Jacobian at the TCP, base frame, linear rows first: (6, 6) or (N, 6, 6)."""
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """Joint torques [N m] by recursive Newton-Euler: (6,) or (N, 6)."""
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Joint-space mass matrix [kg m^2]: (6, 6) or (N, 6, 6)."""
    def gravity(self, q: ArrayLike) -> FloatArray:
        """Gravity torques [N m]: (6,) or (N, 6)."""

class IkBatch(Sequence[FloatArray]):
    """The IK of N poses: batch[i] is pose i's (k_i, 6) solutions [rad], rows of ``solutions``."""

    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> FloatArray: ...  # type: ignore[override]
    @property
    def solutions(self) -> FloatArray:
        """Every solution of every pose, (M, 6) [rad] (read-only)."""
    @property
    def offsets(self) -> npt.NDArray[np.int64]:
        """Pose i's rows are solutions[offsets[i]:offsets[i + 1]], shape (N + 1,)."""
    @property
    def counts(self) -> npt.NDArray[np.int64]:
        """Solutions per pose, shape (N,)."""

class BSpline:
    """An interpolating B-spline as SciPy's BSpline: knots ``t``, coefficients ``c``, degree ``k``."""

    @property
    def t(self) -> FloatArray:
        """Knots, shape (nt + k + 1,) (read-only)."""
    @property
    def c(self) -> FloatArray:
        """Coefficients, shape (nt,) + the trailing shape of y (read-only)."""
    @property
    def k(self) -> int:
        """Degree."""
    @property
    def axis(self) -> int:
        """Interpolation axis of ``c`` (0)."""
    extrapolate: bool
    def __call__(self, x: ArrayLike, nu: int = 0, extrapolate: Optional[bool] = None) -> FloatArray:
        """The nu-th derivative at x, shape ``x.shape + c.shape[1:]``."""

def make_interp_spline(
    x: ArrayLike,
    y: ArrayLike,
    k: int = 3,
    t: None = None,
    bc_type: Union[None, str, Tuple[_Side, _Side]] = None,
    axis: int = 0,
    check_finite: bool = True,
) -> BSpline:
    """SciPy's make_interp_spline for odd k = 3, 5, 7 (same knots, coefficients, end conditions)."""

class Plan:
    """The result of an experiment (``burnish.plan``): nodes, every method's trajectory, the summary."""

    @property
    def summary(self) -> Dict[str, Any]:
        """The dict that ``summary.json`` holds (units in the key names)."""
    @property
    def methods(self) -> List[str]:
        """Method names in run order: some of linear, lspb, quintic, bspline, cartesian."""
    @property
    def violating_methods(self) -> List[str]:
        """Methods whose trajectory breaks a joint limit."""
    @property
    def nodes(self) -> Dict[str, FloatArray]:
        """``t`` (N,) [s], ``q``, ``qd``, ``qdd`` (N, 6) [rad, rad/s, rad/s²]."""
    def trajectory(self, method: str) -> Dict[str, FloatArray]:
        """``t`` (N,) [s]; ``q``, ``qd``, ``qdd``, ``qddd`` (N, 6); with energy, ``tau`` (N, 6) [N m]
        and ``power`` (N,) total electrical power [W]."""
    def write(self, out_dir: Union[str, PathLike[str]], force: bool = False, allow_violations: bool = False) -> List[str]:
        """Writes the files of ``burnish plan`` into out_dir (swapped in whole); returns their names."""

def plan(config: Union[None, str, PathLike[str], Dict[str, Any]] = None) -> Plan:
    """Runs an experiment: None (the paper's), a TOML file, or a dict with the file's keys."""

class Mesh:
    """A part's triangle mesh in the workpiece frame [m]: vertices, triangles, normals, defects."""

    @staticmethod
    def load(
        path: Union[str, PathLike[str]], units: str = "mm", flip: bool = False, fix_winding: bool = False
    ) -> Mesh:
        """A mesh file (.stl, .ply, .obj) in ``units`` (``"mm"`` or ``"m"``); ``fix_winding`` orients the faces coherently."""
    @staticmethod
    def from_arrays(
        vertices: ArrayLike,
        triangles: ArrayLike,
        units: str = "m",
        flip: bool = False,
        name: str = "mesh",
        fix_winding: bool = False,
    ) -> Mesh:
        """A mesh from vertices (V, 3) in ``units`` and triangles (T, 3) of vertex indices."""
    @property
    def name(self) -> str:
        """The name given at load (the file path)."""
    @property
    def vertices(self) -> FloatArray:
        """Vertex positions, (V, 3) [m]."""
    @property
    def triangles(self) -> npt.NDArray[np.int64]:
        """Vertex indices, (T, 3), counter-clockwise about the outward normal."""
    @property
    def face_normals(self) -> FloatArray:
        """Unit face normals, (T, 3)."""
    @property
    def vertex_normals(self) -> FloatArray:
        """Unit angle-weighted vertex normals, (V, 3)."""
    @property
    def bounds(self) -> FloatArray:
        """Bounding box corners, (2, 3) [m]."""
    @property
    def defects(self) -> Dict[str, Any]:
        """Degenerate triangles, boundary / non-manifold / inconsistent edges, loops, closed, volume [m^3]."""
    @property
    def stats(self) -> Dict[str, Any]:
        """Triangles, vertices, bbox_min_m, bbox_max_m, area_m2 and the defects."""
    @property
    def boundary_loops(self) -> List[npt.NDArray[np.int64]]:
        """Boundary loops as vertex-index arrays."""
    def closest_point(self, points: ArrayLike) -> Tuple[Any, Any, Any]:
        """(closest (N, 3) [m], triangle (N,) int64, distance (N,) [m]) for points (N, 3); scalars for one point (3,)."""

def toolpath(mesh: Mesh, planner: str = "raster", **params: Any) -> Dict[str, Any]:
    """The passes of ``burnish toolpath``: the CSV's columns (pass, s_m, x_m, y_m, z_m, nx, ny, nz,
    qw, qx, qy, qz) as arrays and ``summary``; params are the planner and tool keys (mm, deg)."""

def removal(
    tool: Dict[str, Any],
    surface: Dict[str, Any],
    trajectory: Optional[Dict[str, Any]] = None,
    optimize: Optional[Dict[str, Any]] = None,
    contact_gap_mm: Optional[float] = None,
    passes: Optional[Dict[str, float]] = None,
) -> Dict[str, Any]:
    """The ``burnish removal`` request with arrays: x_mm, y_mm, depth_um (ny, nx) [um], metrics;
    with optimize also path (xyz_mm, feed_mm_s, t_s), residual_um, metrics_before, residual."""

def topp(
    s: ArrayLike,
    q: ArrayLike,
    qd_max: ArrayLike,
    qdd_max: ArrayLike,
    qddd_max: Optional[ArrayLike] = None,
    bc_type: Optional[str] = "not-a-knot",
    gridpoints: Optional[int] = None,
    sd_start: float = 0.0,
    sd_end: float = 0.0,
    sample_dt_s: float = 0.001,
) -> Dict[str, Any]:
    """The time-optimal timing of CubicSpline(s, q, bc_type) (s (n,), q (n, 6) [rad]) under joint
    speed, acceleration and jerk limits (6,) [rad/s, rad/s², rad/s³], as ``burnish topp``:
    duration_s [s]; samples every sample_dt_s [s], the last at duration_s: t, s, sd (m,), q, qd,
    qdd, qddd (m, 6); slowdowns (list of dicts), gridpoints, certificate (dict); with qddd_max also
    second_order_duration_s [s] and jerk_penalty [-]."""
