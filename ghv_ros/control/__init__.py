"""Model-independent control laws of the dissertation (ROS-free, numpy/scipy only).

Modules (one concept each):

- ``projection``          projection operator (1.16)-(1.17), norm-bound functions, Euler step
- ``adaptive_estimates``  Ŵ, δΛ̂ of the chapter 1-3 laws, Λ̂ invertibility (Appendix B)
- ``reference_model``     ẏm = Am ym + Bm r, exact zero-order-hold discretisation
- ``inversion``           (·)† of C g Λ̂ (true inverse or right pseudo-inverse)
- ``bases``               basis functions (2.49)-(2.51) and the F-16 basis of 7.5.1
- ``tracking_ndi``        baseline tracking NDI adaptive law (1.9)-(1.15)
- ``smsc``                sliding mode state constraint law (2.7)-(2.19), (2.40)-(2.42)
- ``bounding_function``   bounding functions (3.7)-(3.15)
- ``bfsc``                bounding function state constraint law (3.16)-(3.21), recovery switch
- ``linear_multistep``    explicit LMMs as data (7.2), (7.6): Euler, AB2, AB3
- ``sampled_data_ndi``    sampled-data NDI (7.13), (7.18)-(7.19), (7.31)-(7.34)
- ``zoh``                 sampler and zero-order hold around any law (sections 7.5-7.6)
- ``command_selection``   pitch-rate command with rate limit (4.32)-(4.43)
- ``validation``          construction-time parameter checks (ValueError naming the parameter)
"""
