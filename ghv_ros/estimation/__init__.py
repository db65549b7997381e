"""State estimation for the observer-based laws of chapters 4-6 (ROS-free components).

Modules: ``longitudinal_observer`` (section 4.4), ``six_dof_observer`` (section 5.4),
``enkf`` (EnKF of (4.133)-(4.137)), ``truth`` (pass-through), ``observer_gains``
(Appendix D and the HO check), ``batch_model`` (the assumed models vectorised over an
ensemble), ``interface`` (EstimateOutput and measurement handling).
"""
