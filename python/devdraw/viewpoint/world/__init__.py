"""Paper 2's world: the room and toys (scene), the renderer (render, over primitives, bounds and
surfaces), the phases and designed motions (tasks, over names, planes, keyframes,
demonstrator_motions and robot_motions; the demonstrator's variation in demonstrator), NAO's
kinematics and camera (robot), one imitative interaction cycle (cycle_config, cycle, the neck PID
in neck, the stepped cycle in physics) and its contacts (contacts: the only module that needs
pymunk), the recorded dataset (dataset), the contact sheet (figures), streaming a cycle to rerun
(stream), and the ``world`` and ``dataset`` commands (commands). ``docs/world.md`` describes the
world."""
