"""afford.targets=rest: the PixelCNN imagines only frames after which the latent barely moves."""

import pytest
import torch

from val_lerobot.datasets.latent_cache import LatentCache
from val_lerobot.errors import UserError
from val_lerobot.recipes.phases import afford as A


def cache(positions: list[list[float]]) -> LatentCache:
    """One episode per list; frame t of an episode has the 1-d latent positions[e][t] (a 1x1 code grid)."""
    flat = [p for episode in positions for p in episode]
    episode = torch.cat([torch.full((len(p),), e) for e, p in enumerate(positions)])
    frame = torch.cat([torch.arange(len(p)) for p in positions])
    return LatentCache(codes=torch.arange(len(flat)).view(-1, 1, 1), episode_index=episode, frame_index=frame,
                       codebook=torch.tensor(flat).view(-1, 1), encoder_hash="h", image_key="observation.image")


def test_latent_steps_stay_inside_episodes():
    steps = A.latent_steps(cache([[0.0, 1.0, 3.0], [10.0, 10.5]]), chunk=2)
    assert steps[:2].tolist() == [1.0, 2.0] and steps[3].item() == 0.5
    assert steps[2].isnan() and steps[4].isnan()  # last frames have no next frame (not the next episode's first)


def test_rest_frames_are_the_smallest_steps_and_never_a_last_frame():
    # moves of 2 between pauses: frames 1 and 4 of the first episode are followed by no motion
    latents = cache([[0, 2, 2, 4, 6, 6, 8], [0, 0.1, 2.1, 4.1]])
    rest = A.rest_frames(latents, 0.3)  # 3 of the 9 steps are small: 0, 0 and 0.1
    assert rest.tolist() == [False, True, False, False, True, False, False, True, False, False, False]
    assert A.rest_frames(latents, 1.0).sum() == 9  # every frame with a next frame, and no last frame


def test_an_episode_of_one_frame_each_is_refused():
    with pytest.raises(UserError, match="at least 2 frames"):
        A.rest_frames(cache([[0.0], [1.0]]), 0.2)
