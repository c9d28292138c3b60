"""The modal-reduction study: how far each thesis frame can be reduced against the full-FE reference,
and its report.
"""
