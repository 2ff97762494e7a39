"""A memo for Taichi's source-position messages (compile time of big kernels).

Taichi's AST transformer formats a position message (file, line, the source
line and a ``^^^`` hint wrapped by ``textwrap``) for *every* statement and
expression it visits, although the message is only read when something goes
wrong. A ``ti.func`` is transformed again at every call site, so gearti's big
kernels format the same few hundred messages tens of thousands of times:
planetary001p's one-tangent kernel visits 94 000 nodes, and formatting took
about a third of its first compile (``benchmarks/compile_time.py``, eighth
session). :func:`install` wraps ``ASTTransformerContext.get_pos_info`` in a
memo keyed by everything the message is built from (the function's file, first
line, name and indent, the node's type and span, and its source lines), so each
message is formatted once per process and the result is the same string.
"""
from __future__ import annotations

_INSTALLED = False


def _key(ctx, node):
    # every source line of the node's span (a superset of the lines the message prints, and they
    # fix where a block's body starts): the same file can hold other source later in a process
    # (a reloaded module, IPython's cells)
    return (ctx.file, ctx.lineno_offset, ctx.func.func.__name__, ctx.indent, type(node).__name__,
            node.lineno, node.end_lineno, node.col_offset, node.end_col_offset,
            tuple(ctx.src[node.lineno - 1:node.end_lineno]))


def install():
    """Memoise Taichi's position messages (idempotent); returns the patched class."""
    global _INSTALLED
    from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext

    if _INSTALLED:
        return ASTTransformerContext
    original = ASTTransformerContext.get_pos_info
    memo: dict = {}

    def get_pos_info(self, node):
        try:
            key = _key(self, node)
        except (AttributeError, IndexError, TypeError):  # not a positioned node: no memo
            return original(self, node)
        msg = memo.get(key)
        if msg is None:
            msg = memo[key] = original(self, node)
        return msg

    get_pos_info.__wrapped__ = original
    ASTTransformerContext.get_pos_info = get_pos_info
    _INSTALLED = True
    return ASTTransformerContext
