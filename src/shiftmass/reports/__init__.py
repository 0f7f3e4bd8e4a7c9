"""Reports built on the analyses: the claim-by-claim reproduction of the paper (``shiftmass reproduce``)."""
