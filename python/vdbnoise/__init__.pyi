# Type stubs of the vdbnoise package (python/vdbnoise/__init__.py).
from os import PathLike
from typing import Any, Callable, Dict, Literal, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

Points = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Values = Union[FloatArray, np.float64]
Precision = Literal["double", "float"]
CompatName = Literal["default", "pbrt"]
NoiseName = Literal["perlin", "fbm", "turbulence", "windy", "wrinkled", "dots", "dots3d",
                    "marble", "worley"]
Feature = Literal["F1", "F2", "F3", "F4", "F2-F1"]
Metric = Literal["euclidean", "manhattan", "chebyshev"]
Output = Union[str, "PathLike[str]"]
Grids = Dict[str, Any]  # name -> pyopenvdb grid
Progress = Optional[Callable[[int], Optional[bool]]]  # progress(percent); False cancels

class Cancelled(KeyboardInterrupt): ...

def sample(points: Points, noise: NoiseName = ..., *, octaves: int = ..., omega: float = ...,
           octave_bias: float = ..., seed: int = ..., compat: CompatName = ...,
           scale: float = ..., variation: float = ..., feature: Feature = ...,
           metric: Metric = ..., density: float = ..., precision: Precision = ...,
           dpdx: Optional[Points] = ..., dpdy: Optional[Points] = ...) -> Values: ...
def perlin(points: Points, *, seed: int = ..., precision: Precision = ...) -> Values: ...
def fbm(points: Points, *, octaves: int = ..., omega: float = ..., octave_bias: float = ...,
        seed: int = ..., compat: CompatName = ..., precision: Precision = ...,
        dpdx: Optional[Points] = ..., dpdy: Optional[Points] = ...) -> Values: ...
def turbulence(points: Points, *, octaves: int = ..., omega: float = ...,
               octave_bias: float = ..., seed: int = ..., compat: CompatName = ...,
               precision: Precision = ..., dpdx: Optional[Points] = ...,
               dpdy: Optional[Points] = ...) -> Values: ...
def worley(points: Points, *, feature: Feature = ..., metric: Metric = ...,
           density: float = ..., seed: int = ...) -> Values: ...
@overload
def marble(points: Points, *, scale: float = ..., variation: float = ..., octaves: int = ...,
           omega: float = ..., octave_bias: float = ..., seed: int = ...,
           compat: CompatName = ..., precision: Precision = ..., dpdx: Optional[Points] = ...,
           dpdy: Optional[Points] = ...) -> FloatArray: ...
@overload
def marble(points: None = ..., *, output: Output, **kwargs: Any) -> str: ...
@overload
def marble(points: None = ..., **kwargs: Any) -> Grids: ...
def curl(points: Points, *, octaves: float = ..., omega: float = ..., seed: int = ...,
         compat: CompatName = ..., precision: Precision = ...) -> FloatArray: ...
def gradient(points: Points, *, octaves: float = ..., omega: float = ..., seed: int = ...,
             compat: CompatName = ..., precision: Precision = ...) -> Tuple[Values, FloatArray]: ...
@overload
def run(scene: Union[Mapping[str, Any], str], output: Output,
        progress: Progress = ...) -> str: ...
@overload
def run(scene: Union[Mapping[str, Any], str], output: None = ...,
        progress: Progress = ...) -> Union[str, Grids]: ...
@overload
def cloud(*, output: Output, **kwargs: Any) -> str: ...
@overload
def cloud(**kwargs: Any) -> Grids: ...
@overload
def cloudscape(*, output: Output, **kwargs: Any) -> str: ...
@overload
def cloudscape(**kwargs: Any) -> Grids: ...
@overload
def field(noise: str = ..., *, output: Output, **kwargs: Any) -> str: ...
@overload
def field(noise: str = ..., **kwargs: Any) -> Grids: ...
