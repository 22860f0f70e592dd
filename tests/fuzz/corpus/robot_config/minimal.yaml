estimator: complex_vo
