"""The fuzz harness's own checks: a case that outgrows the resource estimates' memory
allowance is named as ``memory`` (not left to the kernel's OOM killer), and the cap is
lifted after each case."""

import resource

import numpy as np

from stickslip.models.resources import limits

from .harness import classify_api, labelled, memory_cap


def test_a_case_past_the_memory_allowance_is_named():
    before = resource.getrlimit(resource.RLIMIT_AS)
    # twice the allowance in one array: refused by the address-space cap before any page is
    # touched (without the cap this would be a 2x-allowance allocation, which the estimates
    # should have refused)
    outcome, detail = classify_api(labelled("huge", lambda: np.ones(int(2 * limits()[0] / 8))))
    assert outcome == "memory" and "huge" in detail
    assert resource.getrlimit(resource.RLIMIT_AS) == before  # the cap is lifted afterwards
    assert classify_api(labelled("small", lambda: np.ones(1000))) == ("ok", "")


def test_the_cap_is_the_process_size_plus_the_allowance():
    with memory_cap():
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        data = np.ones(2**20)  # 8 MB under the cap: fine
    assert soft != resource.RLIM_INFINITY and soft >= limits()[0]
    assert data.sum() == 2**20
