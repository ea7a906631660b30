"""A py_trees blackboard client whose ``get`` and ``set`` of a plain key skip the name work.

py_trees' ``Client.get`` and ``Client.set`` work out a key's absolute name, split it for nested
attributes, check the client's access and look up its remapping at every call (about 3 us
each; the robot's tree reads and writes a few keys at every tick). :class:`Client` does that
work once per key, the first time the key is read or written through py_trees' own path, and
then reads and writes ``Blackboard.storage`` directly. Everything else is py_trees': a nested
name (``"guess.head"``), a key not yet read or written, ``overwrite=False``, a missing value and
every error take py_trees' path, and with the activity stream on (which records each access)
every call does. Registering or unregistering a key forgets what was worked out.
"""

from __future__ import annotations

import typing

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import Access
from typing_extensions import override


class Client(py_trees.blackboard.Client):
    """py_trees' blackboard client, its plain keys' storage names remembered once worked out."""

    def __init__(self, *, name: str | None = None, namespace: str | None = None) -> None:
        super().__init__(name=name, namespace=namespace)
        object.__setattr__(self, "_readable", {})  # key -> storage name (py_trees' setattr writes the blackboard)
        object.__setattr__(self, "_writable", {})

    def _storage_name(self, key: str) -> str | None:
        """Where ``key`` is stored, when this client registered it (None: a namespace, a nested name)."""
        if "." in key:
            return None
        absolute = Blackboard.absolute_name(super().__getattribute__("namespace"), key)
        return typing.cast("str | None", super().__getattribute__("remappings").get(absolute))

    @override
    def get(self, name: str) -> typing.Any:
        """py_trees' ``Client.get``."""
        stored = self._readable.get(name)
        if stored is not None and Blackboard.activity_stream is None:
            try:
                return Blackboard.storage[stored]
            except KeyError:
                pass  # py_trees' path raises its own error
        value = super().get(name)
        stored = self._storage_name(name)
        if stored is not None:  # read through py_trees' checks: the client may read it
            self._readable[name] = stored
        return value

    @override
    def set(self, name: str, value: typing.Any, overwrite: bool = True) -> bool:
        """py_trees' ``Client.set``."""
        stored = self._writable.get(name)
        if stored is not None and overwrite and Blackboard.activity_stream is None:
            Blackboard.storage[stored] = value
            return True
        done = super().set(name, value, overwrite)
        stored = self._storage_name(name)
        if stored is not None:  # written through py_trees' checks: the client may write it
            self._writable[name] = stored
        return done

    @override
    def register_key(self, key: str, access: Access, required: bool = False, remap_to: str | None = None) -> None:
        """py_trees' ``Client.register_key``; what was worked out of the keys is forgotten."""
        self._forget()
        super().register_key(key, access, required, remap_to)

    @override
    def unregister_key(self, key: str, clear: bool = True, update_namespace_cache: bool = True) -> None:
        """py_trees' ``Client.unregister_key``; what was worked out of the keys is forgotten."""
        self._forget()
        super().unregister_key(key, clear, update_namespace_cache)

    def _forget(self) -> None:
        self._readable.clear()
        self._writable.clear()


def attach_client(behaviour: py_trees.behaviour.Behaviour, name: str, namespace: str) -> Client:
    """A :class:`Client` attached to ``behaviour``, as py_trees' ``attach_blackboard_client`` attaches its own."""
    client = Client(name=name, namespace=namespace)
    behaviour.blackboards.append(client)
    return client
